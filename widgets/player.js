// The self-contained replay page written by `%export html`: no kernel, no network.
// The page inlines meshcat's viewer bundle (window.MeshCat), the scene as packed
// meshcat commands (base64 msgpack in #jointlang-data) and the run as a meshcat
// animation; this script builds the viewer and drives play/pause and the scrubber.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("jointlang-data").textContent);
  const pane = document.getElementById("jointlang-pane");
  const viewer = new MeshCat.Viewer(pane);
  const setSize = viewer.set_3d_pane_size.bind(viewer);
  viewer.set_3d_pane_size = (w, h) =>
    setSize(w === undefined ? Math.max(1, pane.offsetWidth) : w, h === undefined ? Math.max(1, pane.offsetHeight) : h);
  viewer.set_3d_pane_size();

  const decode = (b64) => {
    const text = atob(b64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    return bytes;
  };
  for (const command of data.commands) viewer.handle_command_bytearray(decode(command));

  const play = document.getElementById("jointlang-play");
  const scrub = document.getElementById("jointlang-scrub");
  const clock = document.getElementById("jointlang-time");
  const animator = viewer.animator;
  const duration = data.duration || 0;
  const show = (t) => {
    clock.textContent = "t = " + t.toFixed(2) + " s";
  };
  if (!data.animation || duration <= 0) {
    play.disabled = true;
    scrub.disabled = true;
    show(0);
  } else {
    viewer.handle_command_bytearray(decode(data.animation));
    // three.js applies only scheduled actions: schedule them paused, then seek.
    const seek = (t) => {
      animator.pause();
      for (const action of animator.actions) {
        action.play();
        action.paused = true;
      }
      animator.seek(t);
    };
    const start = () => {
      for (const action of animator.actions) action.paused = false;
      animator.play();
    };
    seek(0);
    scrub.max = String(duration);
    scrub.step = String(data.dt || 0.01);
    const label = () => {
      play.textContent = animator.playing ? "Pause" : "Play";
    };
    let following = false; // the clock follows a play that the end of the run, not a click, stops
    play.addEventListener("click", () => {
      if (animator.playing) {
        following = false;
        seek(Math.min(duration, animator.time || 0));
      } else {
        seek(Number(scrub.value) >= duration - 1e-9 ? 0 : Number(scrub.value));
        start();
      }
      label();
    });
    scrub.addEventListener("input", () => {
      seek(Number(scrub.value));
      show(Number(scrub.value));
      label();
    });
    const follow = () => {
      if (animator.playing) {
        const t = Math.min(duration, animator.time || 0);
        scrub.value = String(t);
        show(t);
        following = true;
      } else if (following) {
        following = false; // the animation reached its end between two frames: so does the clock
        scrub.value = String(duration);
        show(duration);
      }
      label();
      requestAnimationFrame(follow);
    };
    show(0);
    label();
    requestAnimationFrame(follow);
  }
  window.jointlangViewer = viewer;
  document.body.dataset.jointlangReady = "1";
})();
