// The controls of a %view panel: title, joint sliders, Home / Reset, trace / keep / axes checkboxes,
// speed menu, readout, replay (slider, play button, clock) and the status line.
//
// The kernel owns every value here (see jointlang_kernel/viewer/controls.py).  This view never
// writes a trait back; each thing the user does -- an `input`, `change` or `click` event, which
// setting a value from code never fires -- sends one typed message ({type: "drag", joint, value,
// epoch}, {type: "home"}, {type: "trace", value}, {type: "speed", label}, {type: "replay", frame,
// epoch}, ...).  A checkbox or menu the user changed shows the kernel's value again at once and
// changes when the kernel says so.  Every string is shown with textContent.

function element(tag, className = "", text = "") {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text) node.textContent = text;
  return node;
}

function shown(value) {
  return Number.isFinite(value) ? value.toFixed(1) : "?";
}

function checkbox(label, tip) {
  const box = element("label", "jointlang-control-check");
  const input = element("input");
  input.type = "checkbox";
  box.title = tip;
  box.append(input, document.createTextNode(" " + label));
  return { box, input };
}

function button(label, tip, className) {
  const node = element("button", "jointlang-control-button " + className, label);
  node.type = "button";
  node.title = tip;
  return node;
}

function render({ model, el }) {
  el.classList.add("jointlang-view-controls");
  const title = element("div", "jointlang-control-title");
  const armName = element("b");
  const jointCount = element("span", "jointlang-control-count");
  title.append(armName, jointCount);
  const retired = element("div", "jointlang-panel-retired");
  const grid = element("div", "jointlang-joint-grid");
  const sliders = element("div", "jointlang-joint-sliders");
  sliders.appendChild(grid);

  const home = button("Home", "move every joint to its home value", "jointlang-control-home");
  const reset = button("Reset", "home, clear the trace and the limit message", "jointlang-control-reset");
  const buttons = element("div", "jointlang-control-row");
  buttons.append(home, reset);
  const trace = checkbox("trace", "draw a trace of the hand");
  const keep = checkbox("keep earlier traces", "add each run's trace to the earlier ones");
  const axes = checkbox("frame axes", "draw each joint's frame");
  trace.input.classList.add("jointlang-control-trace");
  keep.input.classList.add("jointlang-control-keep");
  axes.input.classList.add("jointlang-control-axes");
  const checks = element("div", "jointlang-control-row");
  checks.append(trace.box, keep.box);
  const axesRow = element("div", "jointlang-control-row");
  axesRow.append(axes.box);
  const speedRow = element("label", "jointlang-control-row jointlang-control-speed-row", "speed ");
  const speed = element("select", "jointlang-control-speed");
  speedRow.appendChild(speed);

  const readout = element("div", "jointlang-readout");
  const table = element("table", "jointlang-readout-table");
  const hand = element("div", "jointlang-readout-hand");
  const clock = element("div", "jointlang-readout-clock");
  readout.append(table, hand, clock);

  const replayLabel = element("div", "jointlang-replay-label");
  const play = button("Play", "play the last run at its own pace", "jointlang-control-play");
  const scrub = element("input", "jointlang-control-scrub");
  scrub.type = "range";
  scrub.min = "0";
  scrub.step = "1";
  scrub.setAttribute("aria-label", "replay");
  const replayRow = element("div", "jointlang-control-row jointlang-replay-row");
  replayRow.append(play, scrub);

  const status = element("div", "jointlang-panel-status");
  const statusMessage = element("b", "jointlang-panel-error");
  const statusHint = element("i", "jointlang-panel-hint");
  status.append(statusMessage, statusHint);

  el.replaceChildren(title, retired, sliders, buttons, checks, axesRow, speedRow, readout, replayLabel, replayRow,
    status);

  const send = (content) => model.send(content);
  let rows = [];
  let timer = null;

  // -- joint sliders --------------------------------------------------------------------
  const build = () => {
    grid.replaceChildren();
    rows = (model.get("joints") || []).map((joint, i) => {
      const row = element("div", "jointlang-joint-slider");
      const tip = joint.tooltip || "";
      const label = element("label", "jointlang-joint-label", joint.label || String(i + 1));
      const input = element("input", "jointlang-joint-input");
      input.type = "range";
      input.min = String(joint.min);
      input.max = String(joint.max);
      input.step = String(joint.step);
      input.setAttribute("aria-label", joint.label || String(i + 1));
      const value = element("span", "jointlang-joint-value");
      const unit = element("span", "jointlang-joint-unit", joint.unit || "");
      input.addEventListener("input", () => {
        const v = Number(input.value);
        value.textContent = shown(v);
        send({ type: "drag", joint: i, value: v, epoch: model.get("epoch") });
      });
      label.title = tip;
      input.title = tip;
      row.append(label, input, value, unit);
      grid.appendChild(row);
      return { input, value };
    });
    jointCount.textContent = `  ${rows.length} joints`;
    update();
  };

  const update = () => {
    const values = model.get("values") || [];
    const disabled = !!model.get("running") || !!model.get("retired");
    rows.forEach((row, i) => {
      const v = values[i];
      const held = row.input.matches(":active"); // the user's thumb stays under the pointer
      if (Number.isFinite(v) && !held) row.input.value = String(v);
      if (!held) row.value.textContent = shown(v);
      row.input.disabled = disabled;
    });
    sliders.classList.toggle("jointlang-joint-sliders-disabled", disabled);
  };

  // -- the replay: a timer here steps the frames at the recording's rate ---------------------
  const frames = () => model.get("replay_frames") || 0;
  const stop = () => {
    if (timer !== null) clearInterval(timer);
    timer = null;
    play.textContent = "Play";
  };
  const sendFrame = (k) => send({ type: "replay", frame: k, epoch: model.get("epoch") });
  play.addEventListener("click", () => {
    if (timer !== null) {
      stop();
      return;
    }
    const last = frames() - 1;
    if (last < 1) return;
    if (Number(scrub.value) >= last) {
      scrub.value = "0";
      sendFrame(0);
    }
    play.textContent = "Pause";
    timer = setInterval(() => {
      const k = Number(scrub.value) + 1; // from where the user may have scrubbed meanwhile
      if (k > frames() - 1) {
        stop();
        return;
      }
      scrub.value = String(k);
      sendFrame(k);
      if (k >= frames() - 1) stop();
    }, Math.max(10, model.get("replay_interval") || 100));
  });
  scrub.addEventListener("input", () => sendFrame(Number(scrub.value)));

  // -- what the kernel shows --------------------------------------------------------------
  const state = () => {
    const running = !!model.get("running");
    const gone = !!model.get("retired");
    armName.textContent = model.get("arm") || "";
    retired.textContent = model.get("retired") || "";
    retired.style.display = gone ? "block" : "none";
    home.disabled = reset.disabled = running || gone;
    trace.input.checked = !!model.get("trace");
    keep.input.checked = !!model.get("keep");
    axes.input.checked = !!model.get("axes");
    trace.input.disabled = keep.input.disabled = axes.input.disabled = speed.disabled = gone;
    const labels = model.get("speeds") || [];
    if ([...speed.options].map((o) => o.value).join("\n") !== labels.join("\n")) {
      speed.replaceChildren(...labels.map((label) => {
        const option = element("option", "", label);
        option.value = label;
        return option;
      }));
    }
    speed.value = model.get("speed") || "";
    const n = frames();
    const noReplay = running || gone || n < 2;
    if (noReplay) stop();
    play.disabled = scrub.disabled = noReplay;
    scrub.max = String(Math.max(n - 1, 0));
    if (timer === null && !scrub.matches(":active")) scrub.value = String(model.get("replay_frame") || 0);
    replayLabel.textContent = model.get("replay_label") || "";
    statusMessage.textContent = model.get("status") || "";
    statusHint.textContent = model.get("hint") ? "hint: " + model.get("hint") : "";
    status.style.display = model.get("status") ? "block" : "none";
    update();
  };

  const showReadout = () => {
    const r = model.get("readout") || {};
    table.replaceChildren(...(r.rows || []).map((cells) => {
      const tr = element("tr");
      cells.forEach((cell, k) => tr.appendChild(element("td", k === 2 ? "jointlang-readout-value" : "", cell)));
      return tr;
    }));
    hand.textContent = r.hand || "";
    clock.textContent = r.clock || "";
  };

  const onCheck = (kind, input) => input.addEventListener("change", () => {
    send({ type: kind, value: input.checked });
    input.checked = !!model.get(kind); // the kernel's value until it says otherwise
  });
  onCheck("trace", trace.input);
  onCheck("keep", keep.input);
  onCheck("axes", axes.input);
  speed.addEventListener("change", () => {
    send({ type: "speed", label: speed.value });
    speed.value = model.get("speed") || "";
  });
  home.addEventListener("click", () => send({ type: "home" }));
  reset.addEventListener("click", () => send({ type: "reset" }));

  build();
  state();
  showReadout();
  const traits = ["arm", "running", "retired", "trace", "keep", "axes", "speeds", "speed", "replay_frames",
    "replay_frame", "replay_label", "status", "hint"];
  traits.forEach((name) => model.on(`change:${name}`, state));
  model.on("change:joints", build);
  model.on("change:values", update);
  model.on("change:readout", showReadout);
  return () => {
    stop();
    traits.forEach((name) => model.off(`change:${name}`, state));
    model.off("change:joints", build);
    model.off("change:values", update);
    model.off("change:readout", showReadout);
  };
}

export default { render };
