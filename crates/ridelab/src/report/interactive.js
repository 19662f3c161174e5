// ridelab report: the interactive charts along the road (report/interactive.rs). Builds every
// <div class="chart"> from its JSON specification with uPlot, links their distance ranges and
// cursors (the charts of one link group: every chart along the road), and records on <body> what
// the browser test checks: data-charts-drawn (charts whose every series drew pixels of its
// colour), data-hygiene ("ok" or what failed) and, with the address ending in #selftest,
// data-linked ("ok" when zooming the first chart along the road set the same range on every
// other one), data-panned and data-wheeled ("ok" when panning the first chart, then zooming it
// with the wheel, moved every other one's range with it).
(function () {
  "use strict";
  var charts = [];
  var linked = {};

  function decode(b64) {
    var bin = atob(b64);
    var bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    var f = new Float32Array(bytes.buffer);
    var out = new Array(f.length);
    for (var j = 0; j < f.length; j++) out[j] = isNaN(f[j]) ? null : f[j];
    return out;
  }

  // Four significant digits and the unit; no "-2.2e-16" for a zero that is not exact.
  function reading(v, unit) {
    if (v == null) return "–";
    var a = Math.abs(v);
    var s = a < 1e-12 ? "0" : (a >= 1e5 || a < 1e-3) ? v.toExponential(3) : String(Number(v.toPrecision(4)));
    return s + " " + unit;
  }

  function build(host) {
    var spec = JSON.parse(document.getElementById("chart-" + host.dataset.chart).textContent);
    var x;
    if (spec.x) {
      x = spec.x;
    } else {
      x = new Array(2 * spec.grid.n);
      for (var b = 0; b < spec.grid.n; b++) {
        x[2 * b] = spec.grid.x0 + (b + 0.25) * spec.grid.w;
        x[2 * b + 1] = spec.grid.x0 + (b + 0.75) * spec.grid.w;
      }
    }
    var data = [x];
    var xname = spec.xlabel.replace(/ \[.*\]$/, "");
    var series = [{ label: xname, value: function (u, v) {
      return v == null ? "–" : spec.xunit === "m" ? v.toFixed(2) + " m" : reading(v, spec.xunit);
    } }];
    // Markers (charts of points): a filled dot for the first dash pattern (contact model), then
    // rings ever wider, so that a point of one model on top of another's leaves both visible.
    var patterns = [];
    spec.series.forEach(function (s) {
      var p = JSON.stringify(s.dash || []);
      if (patterns.indexOf(p) < 0) patterns.push(p);
    });
    spec.series.forEach(function (s) {
      var ring = patterns.indexOf(JSON.stringify(s.dash || []));
      data.push(decode(s.data));
      series.push({
        label: s.label,
        stroke: s.colour,
        dash: s.dash,
        width: 1.5,
        spanGaps: true,
        points: spec.points
          ? { show: true, size: 5 + 5 * ring, width: ring ? 1.5 : 1, stroke: s.colour, fill: ring ? "rgba(0,0,0,0)" : s.colour }
          : { show: false },
        paths: spec.stepped ? uPlot.paths.stepped({ align: 1 }) : spec.points ? function () { return null; } : undefined,
        value: function (u, v) { return reading(v, spec.unit); }
      });
    });
    if (spec.zero) {
      data.push(x.map(function () { return 0; }));
      series.push({ label: spec.zero, stroke: "#777", dash: [5, 4], width: 1, points: { show: false },
        value: function () { return "0 " + spec.unit; } });
    }
    var opts = {
      title: spec.title,
      width: Math.max(300, Math.min(1000, host.clientWidth || 1000)),
      height: spec.height,
      cursor: spec.link ? { sync: { key: "ridelab-" + spec.link }, drag: { x: true, y: false } } : { drag: { x: true, y: false } },
      scales: { x: { time: false } },
      axes: [{ label: spec.xlabel }, { label: spec.ylabel, size: 72 }],
      series: series,
      hooks: {
        setScale: [function (u, key) {
          if (key !== "x" || !spec.link) return;
          // uPlot commits a scale later (a microtask), so the charts set here call this hook
          // after it returns: the range last given to a link group is not given again.
          var range = u.scales.x.min + "," + u.scales.x.max;
          if (linked[spec.link] === range) return;
          linked[spec.link] = range;
          charts.forEach(function (c) {
            if (c !== u && c.ridelabSpec.link === spec.link) c.setScale("x", { min: u.scales.x.min, max: u.scales.x.max });
          });
        }]
      }
    };
    var chart = new uPlot(opts, data, host);
    chart.ridelabSpec = spec;
    // The data's range (a loop: spreading a long array into Math.min overflows the stack).
    var lo = Infinity, hi = -Infinity;
    for (var i = 0; i < x.length; i++) {
      if (x[i] != null && x[i] < lo) lo = x[i];
      if (x[i] != null && x[i] > hi) hi = x[i];
    }
    chart.ridelabFull = [lo, hi];
    panAndWheel(chart);
    charts.push(chart);
  }

  // Pan (shift + drag, or drag with the middle button) and zoom about the cursor (the wheel),
  // within the data's range; a linked chart's others follow through the setScale hook.
  function panAndWheel(u) {
    var over = u.over;
    function clampTo(lo, hi) {
      var full = u.ridelabFull, span = hi - lo;
      if (span >= full[1] - full[0]) return full;
      if (lo < full[0]) return [full[0], full[0] + span];
      if (hi > full[1]) return [full[1] - span, full[1]];
      return [lo, hi];
    }
    over.addEventListener("mousedown", function (e) {
      if (!(e.shiftKey || e.button === 1)) return;
      // Not uPlot's own drag (the zoom selection).
      e.preventDefault();
      e.stopImmediatePropagation();
      var x0 = e.clientX, lo = u.scales.x.min, hi = u.scales.x.max;
      var perPx = (hi - lo) / over.getBoundingClientRect().width;
      function move(m) {
        var r = clampTo(lo - (m.clientX - x0) * perPx, hi - (m.clientX - x0) * perPx);
        u.setScale("x", { min: r[0], max: r[1] });
      }
      function up() {
        document.removeEventListener("mousemove", move);
        document.removeEventListener("mouseup", up);
      }
      document.addEventListener("mousemove", move);
      document.addEventListener("mouseup", up);
    }, true);
    over.addEventListener("wheel", function (e) {
      var lo = u.scales.x.min, hi = u.scales.x.max, full = u.ridelabFull;
      // Zoomed all the way out, the wheel down scrolls the page as anywhere else.
      if (e.deltaY > 0 && lo <= full[0] && hi >= full[1]) return;
      e.preventDefault();
      var rect = over.getBoundingClientRect();
      var at = lo + (hi - lo) * (e.clientX - rect.left) / rect.width;
      var f = e.deltaY < 0 ? 0.8 : 1.25;
      var r = clampTo(at - (at - lo) * f, at + (hi - at) * f);
      u.setScale("x", { min: r[0], max: r[1] });
    }, { passive: false });
  }

  // Pixels of the canvas within 40 (summed over red, green, blue) of each data series' colour.
  function drawn(chart) {
    var c = chart.ctx.canvas;
    var img = chart.ctx.getImageData(0, 0, c.width, c.height).data;
    return chart.ridelabSpec.series.map(function (s) {
      var m = /rgb\((\d+),(\d+),(\d+)\)/.exec(s.colour);
      var r = +m[1], g = +m[2], b = +m[3], n = 0;
      for (var p = 0; p < img.length; p += 4) {
        if (img[p + 3] > 200 && Math.abs(img[p] - r) + Math.abs(img[p + 1] - g) + Math.abs(img[p + 2] - b) <= 40) n++;
      }
      return n;
    });
  }

  function check() {
    var complete = 0, problems = [];
    charts.forEach(function (chart, ci) {
      var own = drawn(chart);
      if (own.length > 0 && own.every(function (n) { return n > 0; })) complete++;
      else problems.push("chart " + ci + " series pixels " + own.join(","));
      var colours = chart.ridelabSpec.series.map(function (s) { return s.colour; });
      colours.forEach(function (col, i) {
        if (colours.indexOf(col) !== i) problems.push("chart " + ci + " repeats colour " + col);
      });
      var legend = chart.root.querySelector(".u-legend");
      var over = chart.root.querySelector(".u-over");
      if (legend && over) {
        var a = legend.getBoundingClientRect(), o = over.getBoundingClientRect();
        var overlap = a.left < o.right && a.right > o.left && a.top < o.bottom && a.bottom > o.top;
        if (overlap) problems.push("chart " + ci + " legend over the plotted area");
      }
      chart.root.parentNode.dataset.seriesDrawn = own.join(",");
    });
    document.body.dataset.chartsDrawn = String(complete);
    document.body.dataset.hygiene = problems.length ? problems.join("; ") : "ok";
    var road = charts.filter(function (c) { return c.ridelabSpec.link === "road"; });
    if (location.hash === "#selftest" && road.length > 0) {
      var first = road[0];
      var lo = first.scales.x.min, hi = first.scales.x.max;
      var m0 = lo + 0.4 * (hi - lo), m1 = lo + 0.45 * (hi - lo);
      first.setScale("x", { min: m0, max: m1 });
      // uPlot commits a new scale with its next redraw.
      setTimeout(function () {
        var tol = 1e-9 * Math.max(1, Math.abs(hi));
        var at = function (a, b) {
          return road.filter(function (c) {
            return Math.abs(c.scales.x.min - a) <= tol && Math.abs(c.scales.x.max - b) <= tol;
          }).length;
        };
        var followed = at(m0, m1);
        document.body.dataset.linked = followed === road.length ? "ok" : "followed " + followed + " of " + road.length;
        document.body.dataset.linkedRange = m0.toFixed(3) + "," + m1.toFixed(3);
        // Pan: shift + drag the first chart 100 px to the left moves every chart's range right
        // by 100 px of the first's scale.
        var rect = first.over.getBoundingClientRect();
        var y = rect.top + rect.height / 2, x = rect.left + rect.width / 2;
        var shift = 100 * (m1 - m0) / rect.width;
        first.over.dispatchEvent(new MouseEvent("mousedown", { clientX: x, clientY: y, shiftKey: true, bubbles: true }));
        document.dispatchEvent(new MouseEvent("mousemove", { clientX: x - 100, clientY: y, shiftKey: true, bubbles: true }));
        document.dispatchEvent(new MouseEvent("mouseup", { clientX: x - 100, clientY: y, bubbles: true }));
        setTimeout(function () {
          var p0 = m0 + shift, p1 = m1 + shift;
          var panned = at(p0, p1);
          document.body.dataset.panned = panned === road.length ? "ok" : "followed " + panned + " of " + road.length;
          // The wheel, one step up at the middle: the range shrinks to 0.8 of itself about it.
          first.over.dispatchEvent(new WheelEvent("wheel", { clientX: x, clientY: y, deltaY: -100, bubbles: true, cancelable: true }));
          setTimeout(function () {
            var mid = (p0 + p1) / 2;
            var wheeled = at(mid - 0.4 * (p1 - p0), mid + 0.4 * (p1 - p0));
            document.body.dataset.wheeled = wheeled === road.length ? "ok" : "followed " + wheeled + " of " + road.length;
          }, 50);
        }, 50);
      }, 50);
    }
  }

  window.addEventListener("load", function () {
    try {
      document.querySelectorAll("div.chart[data-chart]").forEach(build);
      // uPlot draws its first frame in a microtask: a timer runs after it. (Not an animation
      // frame: a headless browser on a busy machine may dump the page before one comes.)
      setTimeout(check, 0);
    } catch (e) {
      document.body.dataset.chartError = String(e);
      throw e;
    }
  });

  // Each table's rows as CSV, from the page (no network): the button before the table.
  window.ridelabCsv = function (button) {
    var table = button.parentNode.querySelector("table");
    var lines = [];
    table.querySelectorAll("tr").forEach(function (tr) {
      var cells = [];
      tr.querySelectorAll("th,td").forEach(function (c) {
        var t = c.textContent;
        cells.push(/[",\r\n]/.test(t) ? '"' + t.replace(/"/g, '""') + '"' : t);
      });
      lines.push(cells.join(","));
    });
    var blob = new Blob([lines.join("\n") + "\n"], { type: "text/csv" });
    var a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = button.dataset.file;
    document.body.appendChild(a);
    a.click();
    a.remove();
  };
})();
