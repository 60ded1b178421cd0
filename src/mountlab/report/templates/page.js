// mountlab report: draws every figure spec once the page has loaded, and runs the mode animations.
(function () {
  "use strict";
  var CONFIG = { responsive: true, displaylogo: false };
  var PHASES = 36;        // frames per period of the animation
  var FRAME_MS = 60;

  function drawAll() {
    var specs = document.querySelectorAll("script.ml-figure-spec");
    var pending = [];
    specs.forEach(function (node) {
      var spec = JSON.parse(node.textContent);
      var div = document.getElementById(node.dataset.div);
      pending.push(Plotly.newPlot(div, spec.data, spec.layout || {}, CONFIG));
    });
    return Promise.all(pending).then(function () {
      document.body.dataset.figuresDrawn = String(specs.length);
    });
  }

  // Displacement [mm] of body-fixed points p [mm] for body motion q (m, rad): 1000 t + θ × p.
  function moved(base, q, s) {
    var n = base.x.length, x = new Array(n), y = new Array(n), z = new Array(n);
    for (var i = 0; i < n; i++) {
      var px = base.x[i], py = base.y[i], pz = base.z[i];
      if (px === null) { x[i] = null; y[i] = null; z[i] = null; continue; }
      x[i] = px + s * (1000 * q[0] + q[4] * pz - q[5] * py);
      y[i] = py + s * (1000 * q[1] + q[5] * px - q[3] * pz);
      z[i] = pz + s * (1000 * q[2] + q[3] * py - q[4] * px);
    }
    return { x: x, y: y, z: z };
  }

  // Largest displacement magnitude [mm] of the points over a period, per unit scale.
  function peak(bases, re, im) {
    var top = 0;
    bases.forEach(function (base) {
      var a = moved(base, re, 1), b = moved(base, im, 1);
      for (var i = 0; i < base.x.length; i++) {
        if (base.x[i] === null) continue;
        var d = Math.pow(a.x[i] - base.x[i], 2) + Math.pow(a.y[i] - base.y[i], 2) + Math.pow(a.z[i] - base.z[i], 2)
              + Math.pow(b.x[i] - base.x[i], 2) + Math.pow(b.y[i] - base.y[i], 2) + Math.pow(b.z[i] - base.z[i], 2);
        top = Math.max(top, Math.sqrt(d));
      }
    });
    return top > 0 ? top : 1;
  }

  function animation(box) {
    var data = JSON.parse(box.querySelector("script.ml-anim-data").textContent);
    var div = document.getElementById(data.div);
    var select = box.querySelector("select.ml-mode");
    var slider = box.querySelector("input.ml-amplitude");
    var shown = box.querySelector(".ml-amplitude-value");
    var button = box.querySelector("button.ml-play");
    var caption = box.querySelector(".ml-caption");
    var frame = 0, timer = null;

    function draw() {
      var mode = data.modes[Number(select.value)];
      var scale = Number(slider.value) / peak(data.bases, mode.re, mode.im);
      var phase = 2 * Math.PI * (frame % PHASES) / PHASES, c = Math.cos(phase), s = Math.sin(phase);
      var q = mode.re.map(function (r, i) { return r * c - mode.im[i] * s; });  // Re(φ e^{jθ})
      var xs = [], ys = [], zs = [];
      data.bases.forEach(function (base) { var m = moved(base, q, scale); xs.push(m.x); ys.push(m.y); zs.push(m.z); });
      Plotly.restyle(div, { x: xs, y: ys, z: zs }, data.traces);
      box.dataset.frame = String(frame);
      shown.textContent = slider.value + " mm";
      caption.textContent = mode.label;
    }
    function tick() { frame += 1; draw(); }
    button.addEventListener("click", function () {
      if (timer === null) { timer = setInterval(tick, FRAME_MS); button.textContent = "Pause"; box.dataset.playing = "1"; }
      else { clearInterval(timer); timer = null; button.textContent = "Play"; box.dataset.playing = "0"; }
    });
    select.addEventListener("change", function () { frame = 0; draw(); });
    slider.addEventListener("input", draw);
    draw();
  }

  window.addEventListener("load", function () {
    drawAll().then(function () {
      document.querySelectorAll(".ml-animation").forEach(animation);
      document.body.dataset.ready = "1";
    });
  });
})();
