"""trust: inverse trust, trust-guided behavior adaptation and its explanation (Floyd & Aha)."""

__version__ = "0.1.0"
