"""What trustcli/sim/ imports from the file layer's former single module, until the
simulator's rewrite imports them from their homes (`trustcli.files.read`,
`trustcli.files.shipped_files`). Nothing else imports from here."""

from trustcli.files.read import read_document
from trustcli.files.shipped_files import shipped

__all__ = ["read_document", "shipped"]
