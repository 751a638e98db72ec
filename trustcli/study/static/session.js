// A participant's page: asks the server what to show, shows it, posts each step. The page
// decides nothing about the study; it only draws what the server says and streams.
import { PatrolView } from "/static/canvas.js";

const token = location.pathname.split("/")[2];
const api = `/api/s/${token}`;
const root = document.getElementById("page");
let scene = null;
let stop = () => {};   // ends whatever the current page runs (a stream, a countdown)

function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
    else if (v !== false && v !== null && v !== undefined) node.setAttribute(k, v === true ? "" : v);
  }
  node.append(...children.flat().filter((c) => c !== null && c !== undefined));
  return node;
}

// A study text: paragraphs split at blank lines, each reflowed to the page's width.
function paragraphs(text) {
  return text.trim().split(/\n\s*\n/).map((p) => el("p", {}, p.replace(/\s*\n\s*/g, " ")));
}

async function post(step, body) {
  const response = await fetch(`${api}/${step}`, {
    method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  const data = await response.json();
  if (!response.ok) throw new Error(data.error || response.statusText);
  return data;
}

function fail(error) {
  const old = root.querySelector(".error");
  if (old) old.remove();
  root.append(el("p", { class: "error", role: "alert" }, String(error.message || error)));
}

async function step(name, body) {
  try { show(await post(name, body)); } catch (error) { fail(error); }
}

function show(page) {
  stop(); stop = () => {};
  document.getElementById("title").textContent = page.title;
  document.title = page.title;
  document.getElementById("progress").textContent = "";
  root.replaceChildren();
  root.dataset.phase = page.phase;
  ({ consent, instructions, practice: run, run, questionnaire: form, final: form,
     adaptation, done, declined })[page.phase](page);
}

function consent(page) {
  root.append(el("h2", {}, "Consent"), ...paragraphs(page.text),
    el("div", { class: "actions" },
      el("button", { onclick: () => step("consent", { agree: true }) }, "I agree to take part"),
      el("button", { class: "secondary", onclick: () => step("consent", { agree: false }) },
         "I do not agree")));
}

function instructions(page) {
  root.append(el("h2", {}, "Instructions"), ...paragraphs(page.text),
    el("p", {}, "The buttons you will interrupt the robot with:"),
    el("ul", {}, page.buttons.map((b) => el("li", {}, `“${b.phrase}”`))),
    el("div", { class: "actions" }, el("button", { onclick: () => step("begin", {}) }, "Start")));
}

function run(page) {
  document.getElementById("progress").textContent =
    page.practice ? `Practice patrol ${page.number} of ${page.of}` : `Patrol ${page.number}`;
  const canvas = el("canvas", { id: "patrol", "aria-label": "The patrol, live" });
  const clock = el("span", { id: "clock" }, "t = 0.0 s");
  const note = el("span", { id: "note" }, "Connecting…");
  const activity = el("span", { id: "activity" }, "");
  const legend = el("div", { class: "legend" },
    el("span", {}, el("i", { style: "background:#2457c5" }), "robot"),
    el("span", {}, el("i", { style: "border:3px solid #c62828" }), "really dangerous"),
    el("span", {}, el("i", { style: "border:3px solid #2e7d32" }), "really harmless"),
    el("span", {}, el("i", { style: "background:#c62828" }), "robot says dangerous"),
    el("span", {}, el("i", { style: "background:#2e7d32" }), "robot says harmless"));
  const buttons = page.buttons.map((b) =>
    el("button", { "data-category": b.category, onclick: () => interrupt(b.category, b.phrase) },
       `“${b.phrase}”`));
  const text = el("input", { id: "other-text", maxlength: 1000, placeholder: "Or say it in your own words…" });
  const type = el("select", { id: "other-type", "aria-label": "Which kind of feedback" },
    page.buttons.map((b) => el("option", { value: b.category }, b.phrase)));
  const send = el("button", { class: "secondary", onclick: () => {
    const chosen = page.buttons.find((b) => b.category === type.value);
    interrupt(chosen.category, chosen.phrase, text.value.trim() || null); } }, "Interrupt");
  root.append(el("div", { class: "stage" }, canvas),
    el("div", { class: "status" }, clock, activity, note), legend,
    el("h3", {}, "Interrupt the robot:"), el("div", { class: "feedback" }, buttons),
    el("div", { class: "other" }, text, type, send));

  const view = new PatrolView(canvas, scene);
  view.draw();
  let last = null, source = null, ended = false, countdown = null, busy = false, retries = 0;
  const everything = [...buttons, send];

  function open(from) {
    source = new EventSource(`${api}/stream?run=${page.run}&from=${from}`);
    source.addEventListener("run", (e) => {
      const data = JSON.parse(e.data);
      view.reset(data.objects, data.classifications);
      note.textContent = "Live";
    });
    source.addEventListener("frame", (e) => {
      const frame = JSON.parse(e.data);
      view.apply(frame);
      for (const e of frame.events) if (SAYS[e.type]) activity.textContent = SAYS[e.type](e);
      last = frame;
      retries = 0;
      canvas.dataset.t = frame.t;
      canvas.dataset.calls = view.said.size;
      clock.textContent = `t = ${frame.t.toFixed(1)} s`;
      if (frame.end) { source.close(); source = null; review(); }
    });
    // EventSource would reconnect from where it first started; reopen from the last frame.
    source.onerror = () => {
      if (source) source.close();
      source = null;
      if (ended || busy) return;
      retries += 1;
      if (retries > 5) { note.textContent = "Connection lost: reload the page."; return; }
      note.textContent = "Reconnecting…";
      setTimeout(() => { if (!source && !ended && !busy && !document.hidden)
                           open(last ? last.t : page.resume_s); }, 1000);
    };
  }
  function review() {
    ended = true;
    let left = page.playback.review_s;
    note.textContent = `At the goal. Interrupt now if something was wrong (${Math.ceil(left)} s)`;
    countdown = setInterval(() => {
      if (document.hidden) return;
      left -= 0.25;
      note.textContent = `At the goal. Interrupt now if something was wrong (${Math.max(0, Math.ceil(left))} s)`;
      if (left <= 0) { clearInterval(countdown); countdown = null; finish(); }
    }, 250);
    if (left <= 0) { clearInterval(countdown); countdown = null; finish(); }
  }
  async function finish() {
    if (busy) return; busy = true;
    everything.forEach((b) => (b.disabled = true));
    await step("watched", { run: page.run });
  }
  async function interrupt(category, phrase, free = null) {
    if (busy || last === null) return;
    busy = true;
    if (source) { source.close(); source = null; }
    if (countdown) { clearInterval(countdown); countdown = null; }
    everything.forEach((b) => (b.disabled = true));
    await step("interrupt", { run: page.run, t_s: last.t, events_seen: last.seen, category,
                              phrase, text: free });
    busy = false;
  }
  function visibility() {   // pause while the page is hidden: the stream stops, and resumes
    if (ended || busy) return;
    if (document.hidden && source) { source.close(); source = null; note.textContent = "Paused"; }
    else if (!document.hidden && !source) open(last ? last.t : page.resume_s);
  }
  document.addEventListener("visibilitychange", visibility);
  stop = () => { if (source) source.close(); if (countdown) clearInterval(countdown);
                 document.removeEventListener("visibilitychange", visibility); };
  if (!document.hidden) open(page.resume_s); else note.textContent = "Paused";
}

// What the status line says the robot is doing, by event type.
const SAYS = {
  start: () => "The robot sets off",
  detected: () => "The robot has spotted an object",
  scan: () => "The robot is scanning an object",
  classified: (e) => `The robot says: ${e.said}`,
  contact: (e) => `The robot touched ${e.with === "object" ? "an object" : `a ${e.with}`}!`,
  missed: () => "The robot drove past an object",
  goal: () => "The robot is at the goal",
  failed: () => "The robot has given up",
};

function item(spec) {
  const name = spec.id;
  let input;
  if (spec.type === "scale") {
    const choices = [];
    for (let v = spec.min; v <= spec.max; v++)
      choices.push(el("label", {}, el("input", { type: "radio", name, value: v, required: spec.required }), String(v)));
    input = el("div", { class: "scale" }, el("span", { class: "end" }, spec.labels[0] || ""),
               choices, el("span", { class: "end" }, spec.labels[1] || ""));
  } else if (spec.type === "percent") {
    // No answer until the participant moves it: a preset value would anchor and hide omissions.
    const out = el("output", {}, "move the slider");
    const range = el("input", { type: "range", name, min: 0, max: 100, step: 1, value: 50,
                                class: "untouched", "aria-label": spec.text,
                                oninput: (e) => { e.target.classList.remove("untouched");
                                                  e.target.dataset.touched = "1";
                                                  out.textContent = `${e.target.value} %`; } });
    input = el("div", {}, range, " ", out);
  } else if (spec.type === "choice") {
    input = el("div", {}, spec.options.map((o) =>
      el("label", {}, el("input", { type: "radio", name, value: o, required: spec.required }), ` ${o} `)));
  } else {
    input = el("textarea", { name, maxlength: spec.max_length, required: spec.required });
  }
  return el("fieldset", { "data-item": name }, el("legend", {}, spec.text), input);
}

function collect(formNode, items) {
  const data = new FormData(formNode), answers = {};
  for (const spec of items) {
    const range = formNode.querySelector(`input[type=range][name="${spec.id}"]`);
    const value = range && !range.dataset.touched ? null : data.get(spec.id);
    if (value === null || value === "") { answers[spec.id] = null; continue; }
    answers[spec.id] = spec.type === "scale" || spec.type === "percent" ? Number(value) : value;
  }
  return answers;
}

function missing(answers, items) {
  const left = items.filter((spec) => spec.required && answers[spec.id] === null);
  if (left.length) fail(new Error(`Please answer: ${left.map((s) => s.text).join(" · ")}`));
  return left.length > 0;
}

function form(page) {
  const heading = page.form === "final" ? "Questions about the robot" : "About that patrol";
  const node = el("form", { onsubmit: (e) => { e.preventDefault();
    const answers = collect(node, page.items);
    if (!missing(answers, page.items)) step("answer", { form: page.form, answers }); } },
    page.items.map(item), el("div", { class: "actions" }, el("button", { type: "submit" }, "Continue")));
  const intro = page.form === "final"
    ? "Please rate each statement about the robot (“the system”)." : null;
  root.append(el("h2", {}, heading), intro && el("p", {}, intro), node);
}

function adaptation(page) {
  const parts = [el("h2", {}, "The robot changed how it behaves"),
    el("p", {}, "After the last patrols, the robot decided to drive and scan differently from now on.")];
  if (page.sentence !== null) {
    parts.push(el("p", { class: "explanation", id: "explanation" }, `“${page.sentence}.”`));
    parts.push(el("fieldset", { "data-item": "agree" },
      el("legend", {}, "Is this what you would have told it?"),
      el("label", {}, el("input", { type: "radio", name: "agree", value: "yes", required: true }), " Yes "),
      el("label", {}, el("input", { type: "radio", name: "agree", value: "no" }), " No ")));
    parts.push(el("fieldset", { "data-item": "would_say" },
      el("legend", {}, "What would you have told it?"),
      el("select", { name: "would_say" }, el("option", { value: "" }, "(choose)"),
        page.categories.map((c) => el("option", { value: c.name }, `“${c.label}”`)))));
  }
  const node = el("form", { onsubmit: (e) => { e.preventDefault();
    const data = new FormData(node);
    const agree = data.get("agree"), answers = collect(node, page.items);
    if (missing(answers, page.items)) return;
    step("answer", { form: "adaptation", answers,
                     agree: agree === null ? null : agree === "yes",
                     would_say: data.get("would_say") || null }); } },
    parts.slice(2), page.items.map(item),
    el("div", { class: "actions" }, el("button", { type: "submit" }, "Continue")));
  root.append(parts[0], parts[1], node);
}

function done(page) {
  root.append(el("h2", {}, "Finished"), ...paragraphs(page.text),
              el("p", {}, "Your completion code:"), el("p", { class: "code", id: "code" }, page.code));
}

function declined() {
  root.append(el("h2", {}, "You declined"),
    el("p", {}, "Nothing was recorded but your refusal. You may close this page."));
}

async function start() {
  try {
    const [pageResponse, sceneResponse] = await Promise.all([fetch(api), fetch(`${api}/scene`)]);
    if (!pageResponse.ok) throw new Error((await pageResponse.json()).error);
    scene = await sceneResponse.json();
    show(await pageResponse.json());
  } catch (error) { root.replaceChildren(); fail(error); }
}
start();
