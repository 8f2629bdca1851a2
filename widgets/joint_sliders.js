// The joint sliders of a %view panel.
//
// The kernel owns every value here: `values` (the pose it shows), `joints` (labels, ranges, steps),
// `disabled` and `epoch`.  This view never writes them back; a drag the user makes -- an `input`
// event, which setting a slider's value from code never fires -- sends one typed message
// {type: "drag", joint, value, epoch}.  So a value the browser rounds to the step, or shows late
// after a run, can never move the arm.

function element(tag, className = "", text = "") {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text) node.textContent = text;
  return node;
}

function shown(value) {
  return Number.isFinite(value) ? value.toFixed(1) : "?";
}

function render({ model, el }) {
  el.classList.add("jointlang-joint-sliders");
  const grid = element("div", "jointlang-joint-grid");
  el.replaceChildren(grid);
  let rows = [];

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
        model.send({ type: "drag", joint: i, value: v, epoch: model.get("epoch") });
      });
      label.title = tip;
      input.title = tip;
      row.append(label, input, value, unit);
      grid.appendChild(row);
      return { input, value };
    });
    update();
  };

  const update = () => {
    const values = model.get("values") || [];
    const disabled = !!model.get("disabled");
    rows.forEach((row, i) => {
      const v = values[i];
      const held = row.input.matches(":active"); // the user's thumb stays under the pointer
      if (Number.isFinite(v) && !held) row.input.value = String(v);
      if (!held) row.value.textContent = shown(v);
      row.input.disabled = disabled;
    });
    grid.classList.toggle("jointlang-joint-sliders-disabled", disabled);
  };

  build();
  model.on("change:joints", build);
  model.on("change:values", update);
  model.on("change:disabled", update);
  return () => {
    model.off("change:joints", build);
    model.off("change:values", update);
    model.off("change:disabled", update);
  };
}

export default { render };
