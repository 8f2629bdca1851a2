// The replay players of a page written by `%export html` or `nbconvert --to jointlang_html`:
// no kernel, no network.  The page inlines meshcat's viewer bundle (window.MeshCat) once;
// each player (.jointlang-replay) holds its scene as packed meshcat commands and its run
// as a meshcat animation (base64 msgpack in .jointlang-replay-data).  This script builds
// one viewer per player and drives its play/pause button and scrubber.
(function () {
  "use strict";
  const decode = (b64) => {
    const text = atob(b64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    return bytes;
  };

  function start(root) {
    const data = JSON.parse(root.querySelector(".jointlang-replay-data").textContent);
    const pane = root.querySelector(".jointlang-replay-pane");
    const viewer = new MeshCat.Viewer(pane);
    const setSize = viewer.set_3d_pane_size.bind(viewer);
    viewer.set_3d_pane_size = (w, h) =>
      setSize(w === undefined ? Math.max(1, pane.offsetWidth) : w, h === undefined ? Math.max(1, pane.offsetHeight) : h);
    viewer.set_3d_pane_size();
    if (typeof ResizeObserver !== "undefined") new ResizeObserver(() => viewer.set_3d_pane_size()).observe(pane);
    for (const command of data.commands) viewer.handle_command_bytearray(decode(command));

    const play = root.querySelector(".jointlang-play");
    const scrub = root.querySelector(".jointlang-scrub");
    const clock = root.querySelector(".jointlang-time");
    const animator = viewer.animator;
    const duration = data.duration || 0;
    const show = (t) => {
      clock.textContent = "t = " + t.toFixed(2) + " s";
    };
    root.jointlangViewer = viewer;
    if (!data.animation || duration <= 0) {
      play.disabled = true;
      scrub.disabled = true;
      show(0);
      return;
    }
    viewer.handle_command_bytearray(decode(data.animation));
    // three.js applies only scheduled actions: schedule them paused, then seek.
    const seek = (t) => {
      animator.pause();
      for (const action of animator.actions) {
        action.play();
        action.paused = true;
      }
      animator.seek(t);
      animator.display_progress(t); // meshcat's seek leaves the animator's clock where it was
    };
    const resume = () => {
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
        const t = Math.min(duration, animator.time || 0);
        seek(t);
        scrub.value = String(t);
        show(t);
      } else {
        seek(Number(scrub.value) >= duration - 1e-9 ? 0 : Number(scrub.value));
        resume();
      }
      label();
    });
    scrub.addEventListener("input", () => {
      // a jump while playing plays on from there; the clock follows the animation, not the old play
      const playing = animator.playing;
      following = false;
      seek(Number(scrub.value));
      if (playing) resume();
      show(Number(scrub.value));
      label();
    });
    const follow = () => {
      if (animator.playing) {
        // three.js pauses every clamped action when its clip ends: the replay is at the run's end
        const finished = animator.actions.length > 0 && animator.actions.every((action) => action.paused);
        const t = finished ? duration : Math.min(duration, animator.time || 0);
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

  for (const root of document.querySelectorAll(".jointlang-replay")) {
    try {
      start(root);
      root.dataset.jointlangReady = "1";
    } catch (err) {
      root.dataset.jointlangReady = "error";
      console.error("JointLang replay:", err);
    }
  }
  document.body.dataset.jointlangReady = "1";
})();
