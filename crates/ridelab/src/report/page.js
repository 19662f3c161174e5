// ridelab report: the page's own checks for the browser test (tests/browser/report.sh), on
// <body>: data-errors (every script error counted), data-plots-rendered (static figures that
// rendered: non-zero size, with lines) and, with the address ending in #figures, data-figures:
// for each figure (each static figure, then each interactive chart, in page order) where it lies
// when shown alone at the page's top-left corner, as the address #figure=K shows figure K for its
// screenshot — its size, its plotting areas, its legends and its data series' colours, in CSS
// pixels (a screenshot at device scale 1 has the same pixels).
(function () {
  "use strict";
  window.addEventListener("error", function () {
    var b = document.body;
    b.dataset.errors = String(Number(b.dataset.errors) + 1);
  });

  function targets() {
    return document.querySelectorAll("figure.plot:not(.interactive), div.chart[data-chart]");
  }

  // Shows only figure `t`, at the top-left corner; returns what puts the page back.
  function isolate(t) {
    var parent = t.parentNode, next = t.nextSibling, body = document.body;
    var hidden = [];
    body.insertBefore(t, body.firstChild);
    Array.prototype.forEach.call(body.children, function (c) {
      if (c !== t && c.tagName !== "SCRIPT" && c.style.display !== "none") {
        hidden.push(c);
        c.style.display = "none";
      }
    });
    var margin = body.style.margin;
    body.style.margin = "8px";
    window.scrollTo(0, 0);
    return function () {
      body.style.margin = margin;
      hidden.forEach(function (c) { c.style.display = ""; });
      parent.insertBefore(t, next);
    };
  }

  function rect(r) {
    return [r.left, r.top, r.right, r.bottom];
  }

  // "rgb(r,g,b)" (a chart's colour) as [r, g, b].
  function rgb(text) {
    var m = /rgb\((\d+),\s*(\d+),\s*(\d+)\)/.exec(text);
    return m ? [+m[1], +m[2], +m[3]] : null;
  }

  // Figure `t`'s geometry as it lies now.
  function geometry(t) {
    var g = { width: t.getBoundingClientRect().right, height: t.getBoundingClientRect().bottom,
      plots: [], legends: [], colours: [] };
    if (t.matches("div.chart")) {
      g.kind = "chart";
      var over = t.querySelector(".u-over"), legend = t.querySelector(".u-legend");
      if (over) g.plots.push(rect(over.getBoundingClientRect()));
      if (legend) g.legends.push(rect(legend.getBoundingClientRect()));
      var spec = JSON.parse(document.getElementById("chart-" + t.dataset.chart).textContent);
      g.colours = spec.series.map(function (s) { return rgb(s.colour); });
    } else {
      g.kind = "svg";
      var svg = t.querySelector("svg"), r = svg.getBoundingClientRect();
      var scale = r.width / svg.viewBox.baseVal.width;
      var areas = function (name) {
        var text = svg.getAttribute(name) || "";
        return text.split(";").filter(Boolean).map(function (a) {
          var v = a.split(",").map(Number);
          return [r.left + v[0] * scale, r.top + v[1] * scale, r.left + v[2] * scale, r.top + v[3] * scale];
        });
      };
      g.plots = areas("data-plot-areas");
      g.legends = areas("data-legend-areas");
      g.colours = (svg.getAttribute("data-series-colours") || "").split(";").filter(Boolean).map(function (c) {
        return c.split(",").map(Number);
      });
    }
    return g;
  }

  window.addEventListener("load", function () {
    var n = 0;
    document.querySelectorAll("figure.plot svg").forEach(function (s) {
      var r = s.getBoundingClientRect();
      if (r.width > 0 && r.height > 0 && s.querySelector("polyline,path,line")) n++;
    });
    document.body.dataset.plotsRendered = String(n);
    document.body.dataset.plotsExpected = String(document.querySelectorAll("figure.plot:not(.interactive)").length);
    // After the charts' first draw (interactive.js builds them on load, draws in a microtask).
    var one = /^#figure=(\d+)$/.exec(location.hash);
    if (one || location.hash === "#figures") {
      setTimeout(function () {
        var all = targets();
        if (one) {
          if (all[+one[1]]) isolate(all[+one[1]]);
          return;
        }
        var out = [];
        Array.prototype.forEach.call(all, function (t) {
          var restore = isolate(t);
          out.push(geometry(t));
          restore();
        });
        document.body.dataset.figures = JSON.stringify(out);
      }, 20);
    }
  });
})();
