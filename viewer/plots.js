// fssim view: the plots (dygraphs), with a cursor at the viewer's time; a click jumps there.
// Each plot keeps its rows as dygraphs takes them ([t, y1, y2, ...]); a live feed appends rows,
// replaces them (reset) or drops the oldest (its window), and refresh() redraws what changed.
'use strict';

var FssimPlots = (function () {
  // Rows [t, y1, y2, ...] for dygraphs; NaN (no sample) becomes null, a gap that is bridged.
  function rows(p) {
    var n = p.t.length, m = p.y.length, out = new Array(n);
    for (var i = 0; i < n; ++i) {
      var r = new Array(m + 1);
      r[0] = p.t[i];
      for (var k = 0; k < m; ++k) { var v = p.y[k][i]; r[k + 1] = isNaN(v) ? null : v; }
      out[i] = r;
    }
    return out;
  }

  function Plots(container, list, plots, onSeek) {
    this.container = container;
    this.items = [];
    this.onSeek = onSeek;
    this.t = 0;
    var self = this;
    plots.forEach(function (p, idx) {
      var item = { plot: p, rows: rows(p), graph: null, el: null, cursor: null, wanted: false,
                   dirty: false };
      self.items.push(item);
      var label = document.createElement('label'), box = document.createElement('input');
      box.type = 'checkbox';
      box.checked = p.shown;
      box.dataset.plot = p.id;
      box.addEventListener('change', function () { self.show(idx, box.checked); });
      label.appendChild(box);
      label.appendChild(document.createTextNode(' ' + p.title + (p.unit ? ' [' + p.unit + ']' : '')));
      list.appendChild(label);
    });
    plots.forEach(function (p, idx) { if (p.shown) self.show(idx, true); });
  }

  Plots.prototype.make = function (item) {
    var p = item.plot, self = this;
    var el = document.createElement('div');
    el.className = 'plot';
    el.dataset.plot = p.id;
    var title = document.createElement('div');
    title.className = 'plot-title';
    title.textContent = p.title + (p.unit ? ' [' + p.unit + ']' : '');
    var legend = document.createElement('div');
    legend.className = 'plot-legend';
    var g = document.createElement('div');
    g.className = 'plot-graph';
    var cursor = document.createElement('div');
    cursor.className = 'plot-cursor';
    el.appendChild(title);
    el.appendChild(legend);
    el.appendChild(g);
    el.appendChild(cursor);
    // Keep the container's order: the plots list order.
    var after = null;
    for (var i = this.items.indexOf(item) + 1; i < this.items.length && !after; ++i)
      if (this.items[i].el && this.items[i].el.parentNode) after = this.items[i].el;
    this.container.insertBefore(el, after);
    item.el = el;
    item.cursor = cursor;
    item.graphEl = g;
    item.graph = new Dygraph(g, item.rows, {
      labels: ['t'].concat(p.labels), connectSeparatedPoints: true, strokeWidth: 1.2,
      legend: 'always', labelsDiv: legend, labelsSeparateLines: false, xlabel: null, ylabel: null,
      axisLabelFontSize: 11, animatedZooms: false, interactionModel: {},
      drawCallback: function () { self.place(item); },
    });
    // interactionModel {} turns off drag-zoom, so a click is a click; restore the click.
    g.addEventListener('click', function (e) {
      if (!item.graph) return;
      var r = item.graph.graphDiv.getBoundingClientRect();
      self.onSeek(item.graph.toDataXCoord(e.clientX - r.left));
    });
  };

  Plots.prototype.show = function (idx, on) {
    var item = this.items[idx];
    item.wanted = on;
    if (on && !item.graph) {
      if (!item.rows.length) return;  // drawn once it has a row (a live plot may start empty)
      this.make(item);
    }
    if (item.el) item.el.hidden = !on;
    if (on) {
      if (item.dirty) { item.graph.updateOptions({ file: item.rows }); item.dirty = false; }
      item.graph.resize();
      this.place(item);
    }
  };

  function byId(items, id) {
    for (var i = 0; i < items.length; ++i) if (items[i].plot.id === id) return items[i];
    return null;
  }

  // A live chunk's plots: their rows appended (a plot the page does not have is left out).
  Plots.prototype.append = function (plots) {
    var self = this;
    plots.forEach(function (p) {
      var item = byId(self.items, p.id);
      if (!item || !p.t.length) return;
      Array.prototype.push.apply(item.rows, rows(p));
      item.dirty = true;
    });
  };
  // A live reset: the rows replaced by the window's.
  Plots.prototype.reset = function (plots) {
    this.items.forEach(function (item) {
      var p = plots.find(function (q) { return q.id === item.plot.id; });
      item.rows = p ? rows(p) : [];
      item.dirty = true;
    });
  };
  // Drops the rows before t0 (the live window's start).
  Plots.prototype.trimBefore = function (t0) {
    this.items.forEach(function (item) {
      var r = item.rows, lo = 0, hi = r.length;
      while (lo < hi) { var mid = (lo + hi) >> 1; if (r[mid][0] < t0) lo = mid + 1; else hi = mid; }
      if (lo > 0) { r.splice(0, lo); item.dirty = true; }
    });
  };
  // Last time of a plot's rows (-Infinity when it has none).
  Plots.prototype.lastTime = function (id) {
    var item = byId(this.items, id);
    return item && item.rows.length ? item.rows[item.rows.length - 1][0] : -Infinity;
  };
  // Redraws the shown plots whose rows changed, and draws the wanted ones that now have rows.
  Plots.prototype.refresh = function () {
    var self = this;
    this.items.forEach(function (item, idx) {
      if (!item.wanted) return;
      if (!item.graph) { if (item.rows.length) self.show(idx, true); return; }
      if (!item.dirty || item.el.hidden) return;
      item.graph.updateOptions({ file: item.rows });
      item.dirty = false;
      self.place(item);
    });
  };

  // The cursor of one plot at the current time: a vertical line over the graph area.
  Plots.prototype.place = function (item) {
    if (!item.graph || !item.cursor) return;
    var x = item.graph.toDomXCoord(this.t);
    var off = item.graphEl.offsetLeft;
    item.cursor.style.transform = 'translateX(' + (off + x).toFixed(1) + 'px)';
    item.cursor.style.top = item.graphEl.offsetTop + 'px';
    item.cursor.style.height = item.graphEl.offsetHeight + 'px';
    item.cursorX = off + x;
  };

  Plots.prototype.setCursor = function (t) {
    this.t = t;
    for (var i = 0; i < this.items.length; ++i) if (this.items[i].graph && !this.items[i].el.hidden) this.place(this.items[i]);
  };

  return { Plots: Plots };
})();
