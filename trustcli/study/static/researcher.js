// The researcher's page: the live list of sessions, and the export.
const token = new URLSearchParams(location.search).get("token");
const body = document.querySelector("#sessions tbody");
document.getElementById("export").href = `/api/researcher/export?token=${encodeURIComponent(token)}`;

function cell(text) { const td = document.createElement("td"); td.textContent = text ?? ""; return td; }

async function refresh() {
  try {
    const response = await fetch(`/api/researcher/sessions?token=${encodeURIComponent(token)}`);
    const data = await response.json();
    if (!response.ok) throw new Error(data.error);
    document.getElementById("title").textContent = `Sessions of ${data.study}`;
    const done = data.sessions.filter((s) => s.phase === "done").length;
    document.getElementById("summary").textContent =
      `${data.sessions.length} sessions, ${done} finished. Updated ${new Date().toLocaleTimeString()}.`;
    body.replaceChildren(...data.sessions.map((s) => {
      const tr = document.createElement("tr");
      tr.append(cell(s.number), cell(s.participant), cell(s.condition), cell(s.by), cell(s.phase),
        cell(s.runs), cell(s.behaviors), cell(s.trust), cell(new Date(s.updated * 1000).toLocaleTimeString()));
      return tr;
    }));
  } catch (error) { document.getElementById("summary").textContent = `Error: ${error.message}`; }
}
refresh();
setInterval(refresh, 2000);
