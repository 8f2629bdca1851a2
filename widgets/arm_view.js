// The JointLang arm view: a meshcat viewer driven over the kernel's own comm.
//
// The kernel sends meshcat commands as binary buffers of custom messages
// ({type: "commands", keys}, each buffer one msgpack-packed command, the format
// of meshcat's own websocket, and keys[i] the state that command overwrites).
//
// Nothing here waits on the kernel's shell channel, which is not served while a
// cell runs (a view shown by `%view` in the cell that then runs a program, a
// page reloaded and Run All):
// * meshcat's viewer bundle comes in every widget's own state, gzip-compressed
//   (`_bundle_gz`); the first view of the page inflates it with the browser's
//   DecompressionStream and injects it once;
// * the model keeps the latest command per state key from the moment it exists
//   (`initialize`), so a view rendered at any time is drawn from the model.
// Only a view of a model restored from the kernel (a reloaded page, a second
// tab), whose model never saw the scene, asks with {type: "ready"}; the kernel
// replays the scene when it is next idle.
//
// At the end of the %view that shows it and before a paced run the kernel asks {type: "run", id};
// once a view of the model draws (its viewer made, the scene applied, a frame painted) the model
// answers {type: "drawing", id}: the %view cell ends, the run's clock starts (the kernel waits a
// bounded time).  The model says {type: "model"} when a page makes it, so a kernel with no page
// showing the view does not wait.  The kernel hears both as they arrive, while a cell runs.
//
// Beside the canvas, the camera pane shows `camera_png` (the picture `%camera`
// took, PNG bytes in one binary buffer) with `camera_caption`; its refresh
// button asks the kernel for a fresh picture with {type: "camera"}.

const BUNDLE_PROMISE = "__jointlangMeshcatBundle";
const STORES = "__jointlangViewStores";

function stores() {
  if (!globalThis[STORES]) globalThis[STORES] = new Map();
  return globalThis[STORES];
}

function under(path, prefix) {
  return path === prefix || path.startsWith(prefix.replace(/\/+$/, "") + "/");
}

// The scene state of one model and the viewers drawing it.
class SceneStore {
  constructor() {
    this.state = new Map(); // "kind|path|property" -> packed command
    this.paths = new Map(); // same key -> path
    this.viewers = new Set();
    this.drawing = 0; // how many views of the model draw
    this.pendingRun = null; // the id of a run the kernel asked about
  }

  // Answer the kernel's question about run `id` once a view draws and the page has painted.
  answerRun(model) {
    if (this.pendingRun === null || !this.drawing) return;
    const id = this.pendingRun;
    this.pendingRun = null;
    requestAnimationFrame(() => requestAnimationFrame(() => model.send({ type: "drawing", id })));
  }

  receive(keys, buffers) {
    buffers.forEach((buf, i) => {
      const key = keys && keys[i];
      if (!key) return;
      const [kind, path] = key;
      if (kind === "delete") {
        for (const [k, p] of this.paths) {
          if (p && under(p, path)) {
            this.state.delete(k);
            this.paths.delete(k);
          }
        }
      }
      const name = key.join("|");
      this.state.delete(name); // re-inserted last, as the kernel's window orders it
      this.state.set(name, buf);
      this.paths.set(name, path);
    });
    for (const viewer of this.viewers) applyBuffers(viewer, buffers);
  }
}

function initialize({ model }) {
  const key = model.get("_key");
  const store = new SceneStore();
  stores().set(key, store);
  const onMessage = (msg, buffers) => {
    if (msg && msg.type === "commands") store.receive(msg.keys, buffers);
    else if (msg && msg.type === "run") {
      store.pendingRun = msg.id;
      store.answerRun(model);
    }
  };
  model.on("msg:custom", onMessage);
  model.send({ type: "model" });
  return () => {
    model.off("msg:custom", onMessage);
    stores().delete(key);
  };
}

function injectBundle(text) {
  // Hide AMD/CommonJS loaders so the UMD bundle defines window.MeshCat.
  const script = document.createElement("script");
  script.textContent =
    "(function(define, module, exports){\n" + text + "\n}).call(self, undefined, undefined, undefined);";
  document.head.appendChild(script);
  return globalThis.MeshCat;
}

async function inflate(view) {
  const bytes = new Uint8Array(view.buffer, view.byteOffset, view.byteLength);
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return new Response(stream).text();
}

function loadMeshcat(model) {
  if (globalThis.MeshCat && globalThis.MeshCat.Viewer) return Promise.resolve(globalThis.MeshCat);
  if (!globalThis[BUNDLE_PROMISE]) {
    const shipped = model.get("_bundle_gz");
    if (!shipped || !shipped.byteLength) return Promise.reject(new Error("the widget carries no viewer bundle"));
    globalThis[BUNDLE_PROMISE] = inflate(shipped).then((text) => {
      const meshcat = injectBundle(text);
      if (!meshcat || !meshcat.Viewer) throw new Error("the meshcat bundle did not define MeshCat.Viewer");
      return meshcat;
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

// A new element of the view: its tag, its class and its text.
function element(tag, className = "", text = "") {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text) node.textContent = text;
  return node;
}

// The camera pane beside the canvas: the picture, its caption and a refresh button.
function cameraPane(model) {
  const aside = element("figure", "jointlang-camera-pane");
  const head = element("div", "jointlang-camera-head");
  const refresh = element("button", "jointlang-camera-refresh", "\u21bb");
  refresh.type = "button";
  refresh.title = "take a fresh camera picture (when the kernel is idle)";
  head.append(element("span", "", "camera"), refresh);
  const img = element("img", "jointlang-camera-picture");
  img.alt = "camera picture";
  const caption = element("figcaption");
  aside.append(head, img, caption);

  let url = null;
  const onPicture = () => {
    const data = model.get("camera_png");
    if (url) URL.revokeObjectURL(url);
    url = null;
    if (data && data.byteLength) {
      const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
      url = URL.createObjectURL(new Blob([bytes], { type: "image/png" }));
      img.src = url;
      aside.classList.add("jointlang-camera-shown");
    } else {
      img.removeAttribute("src");
      aside.classList.remove("jointlang-camera-shown");
    }
  };
  const onCaption = () => {
    caption.textContent = model.get("camera_caption") || "";
    img.alt = caption.textContent || "camera picture";
  };
  const onRefresh = () => model.send({ type: "camera" });
  onPicture();
  onCaption();
  model.on("change:camera_png", onPicture);
  model.on("change:camera_caption", onCaption);
  refresh.addEventListener("click", onRefresh);
  const destroy = () => {
    model.off("change:camera_png", onPicture);
    model.off("change:camera_caption", onCaption);
    refresh.removeEventListener("click", onRefresh);
    if (url) URL.revokeObjectURL(url);
  };
  return { aside, destroy };
}

function render({ model, el }) {
  el.classList.add("jointlang-arm-view");
  const row = element("div", "jointlang-arm-view-row");
  const box = element("div", "jointlang-arm-view-box");
  const pane = element("div", "jointlang-arm-view-pane");
  const overlay = element("div", "jointlang-arm-view-overlay");
  const status = element("div", "jointlang-arm-view-status", "loading the 3D view\u2026");
  box.append(pane, overlay, status);
  const camera = cameraPane(model);
  row.append(box, camera.aside);
  el.appendChild(row);

  let viewer = null;
  let resizeObserver = null;
  let destroyed = false;
  let drawnCounted = false;
  const store = stores().get(model.get("_key"));

  const height = () => Math.max(120, model.get("height") || 420);
  const onHeight = () => {
    box.style.height = height() + "px";
    if (viewer) viewer.set_3d_pane_size();
  };
  onHeight();
  model.on("change:height", onHeight);

  const onOverlay = () => {
    const text = model.get("overlay") || "";
    overlay.textContent = text;
    overlay.style.display = text ? "block" : "none";
  };
  onOverlay();
  model.on("change:overlay", onOverlay);

  // A saved notebook reopened without a kernel never sends the scene.
  const slow = setTimeout(() => {
    status.textContent = "waiting for the kernel\u2026 (run the cell again if the kernel was restarted)";
  }, 8000);

  const drawn = {
    handle_command_bytearray(bytes) {
      viewer.handle_command_bytearray(bytes);
      if (status.isConnected) {
        clearTimeout(slow);
        status.remove();
      }
      if (!drawnCounted && store) {
        drawnCounted = true; // this view draws the scene: a run the kernel holds may start
        store.drawing += 1;
        store.answerRun(model);
      }
    },
  };

  loadMeshcat(model)
    .then((MeshCat) => {
      if (destroyed) return;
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
      el.jointlangViewer = viewer;
      if (!store) return;
      const known = [...store.state.values()];
      store.viewers.add(drawn);
      if (known.length) applyBuffers(drawn, known);
      else model.send({ type: "ready" });
    })
    .catch((err) => {
      clearTimeout(slow);
      status.textContent = "The 3D view could not start: " + err.message;
      status.classList.add("jointlang-arm-view-error");
      el.classList.add("jointlang-arm-view-failed"); // arm_view.css then shows the stored picture
    });

  return () => {
    destroyed = true;
    clearTimeout(slow);
    model.off("change:height", onHeight);
    model.off("change:overlay", onOverlay);
    camera.destroy();
    if (store) store.viewers.delete(drawn);
    if (store && drawnCounted) store.drawing -= 1;
    if (resizeObserver) resizeObserver.disconnect();
    if (viewer) {
      viewer.animate = () => {}; // ends meshcat's requestAnimationFrame loop
      if (viewer.renderer) viewer.renderer.dispose();
    }
  };
}

export default { initialize, render };
