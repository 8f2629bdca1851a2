// The JointLang arm view: a meshcat viewer driven over the kernel's own comm.
//
// The kernel sends meshcat commands as binary buffers of custom messages
// ({type: "commands"}, each buffer one msgpack-packed command, the format of
// meshcat's own websocket).  The meshcat viewer bundle is not fetched from a
// server or a CDN: the first view on the page asks the kernel for the bundle
// shipped in the installed `meshcat` package and injects it once as a script.
// Every view announces itself with {type: "ready"} so the kernel replays the
// scene and the current pose to a view rendered after they were sent.
//
// While the cell that shows the view still runs (say `%view` and a program in
// one cell) the kernel cannot answer, so the first widget of a kernel also
// carries the bundle in its state (`_bundle`), and the commands that reach the
// model before its first view exists are kept for that view.

const BUNDLE_PROMISE = "__jointlangMeshcatBundle";
const EARLY = "__jointlangEarlyCommands";
const EARLY_LIMIT = 500; // messages; later ones are covered by the replay on "ready"

function earlyStore() {
  if (!globalThis[EARLY]) globalThis[EARLY] = new Map();
  return globalThis[EARLY];
}

function initialize({ model }) {
  const key = model.get("_key");
  if (!key) return;
  const kept = [];
  earlyStore().set(key, kept);
  const keep = (msg, buffers) => {
    if (msg && msg.type === "commands" && kept.length < EARLY_LIMIT && earlyStore().get(key) === kept) {
      kept.push(buffers);
    }
  };
  model.on("msg:custom", keep);
  return () => {
    model.off("msg:custom", keep);
    earlyStore().delete(key);
  };
}

function takeEarly(model) {
  const key = model.get("_key");
  const kept = key ? earlyStore().get(key) : undefined;
  if (!kept) return [];
  earlyStore().delete(key);
  return kept;
}

function injectBundle(text) {
  // Hide AMD/CommonJS loaders so the UMD bundle defines window.MeshCat.
  const script = document.createElement("script");
  script.textContent =
    "(function(define, module, exports){\n" + text + "\n}).call(self, undefined, undefined, undefined);";
  document.head.appendChild(script);
  return globalThis.MeshCat;
}

function loadMeshcat(model) {
  if (globalThis.MeshCat && globalThis.MeshCat.Viewer) {
    return Promise.resolve(globalThis.MeshCat);
  }
  const shipped = model.get("_bundle");
  if (!globalThis[BUNDLE_PROMISE] && shipped && shipped.byteLength) {
    try {
      const bytes = new Uint8Array(shipped.buffer, shipped.byteOffset, shipped.byteLength);
      const meshcat = injectBundle(new TextDecoder().decode(bytes));
      if (meshcat && meshcat.Viewer) return Promise.resolve(meshcat);
    } catch (err) {
      console.warn("JointLang: the shipped viewer bundle did not load, asking the kernel", err);
    }
  }
  if (!globalThis[BUNDLE_PROMISE]) {
    globalThis[BUNDLE_PROMISE] = new Promise((resolve, reject) => {
      const onMessage = (msg, buffers) => {
        if (!msg || msg.type !== "bundle") return;
        model.off("msg:custom", onMessage);
        try {
          const buf = buffers[0];
          const bytes = new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
          const meshcat = injectBundle(new TextDecoder().decode(bytes));
          if (meshcat && meshcat.Viewer) resolve(meshcat);
          else reject(new Error("the meshcat bundle did not define MeshCat.Viewer"));
        } catch (err) {
          reject(err);
        }
      };
      model.on("msg:custom", onMessage);
      model.send({ type: "bundle" });
    });
    globalThis[BUNDLE_PROMISE].catch(() => {
      delete globalThis[BUNDLE_PROMISE];
    });
  }
  return globalThis[BUNDLE_PROMISE];
}

function applyBuffers(viewer, buffers) {
  for (const buf of buffers) {
    viewer.handle_command_bytearray(new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength));
  }
}

function render({ model, el }) {
  el.classList.add("jointlang-arm-view");
  const box = document.createElement("div");
  box.className = "jointlang-arm-view-box";
  const pane = document.createElement("div");
  pane.className = "jointlang-arm-view-pane";
  const overlay = document.createElement("div");
  overlay.className = "jointlang-arm-view-overlay";
  const status = document.createElement("div");
  status.className = "jointlang-arm-view-status";
  status.textContent = "loading the 3D view\u2026";
  box.append(pane, overlay, status);
  el.appendChild(box);

  const height = () => Math.max(120, model.get("height") || 420);
  const applyHeight = () => {
    box.style.height = height() + "px";
  };
  applyHeight();

  const showOverlay = () => {
    const text = model.get("overlay") || "";
    overlay.textContent = text;
    overlay.style.display = text ? "block" : "none";
  };
  showOverlay();
  model.on("change:overlay", showOverlay);

  let viewer = null;
  let resizeObserver = null;
  const pending = [];
  const onMessage = (msg, buffers) => {
    if (!msg || msg.type !== "commands") return;
    if (viewer) applyBuffers(viewer, buffers);
    else pending.push(buffers);
  };
  model.on("msg:custom", onMessage);

  // A saved notebook reopened without a kernel never answers the bundle request.
  const slow = setTimeout(() => {
    status.textContent = "waiting for the kernel\u2026 (run the cell again if the kernel was restarted)";
  }, 8000);

  loadMeshcat(model)
    .then((MeshCat) => {
      clearTimeout(slow);
      viewer = new MeshCat.Viewer(pane);
      // meshcat sizes its canvas to the window height; keep it in the box.
      const setSize = viewer.set_3d_pane_size.bind(viewer);
      viewer.set_3d_pane_size = (w, h) =>
        setSize(w === undefined ? Math.max(1, pane.offsetWidth) : w, h === undefined ? height() : h);
      viewer.set_3d_pane_size();
      if (typeof ResizeObserver !== "undefined") {
        resizeObserver = new ResizeObserver(() => viewer.set_3d_pane_size());
        resizeObserver.observe(pane);
      }
      model.on("change:height", () => {
        applyHeight();
        viewer.set_3d_pane_size();
      });
      for (const buffers of takeEarly(model)) applyBuffers(viewer, buffers);
      for (const buffers of pending.splice(0)) applyBuffers(viewer, buffers);
      status.remove();
      el.jointlangViewer = viewer;
      model.send({ type: "ready" });
    })
    .catch((err) => {
      clearTimeout(slow);
      status.textContent = "The 3D view could not start: " + err.message;
      status.classList.add("jointlang-arm-view-error");
    });
  model.on("change:height", applyHeight);

  return () => {
    clearTimeout(slow);
    model.off("msg:custom", onMessage);
    model.off("change:overlay", showOverlay);
    if (resizeObserver) resizeObserver.disconnect();
    if (viewer) {
      viewer.animate = () => {}; // ends meshcat's requestAnimationFrame loop
      if (viewer.renderer) viewer.renderer.dispose();
    }
  };
}

export default { initialize, render };
