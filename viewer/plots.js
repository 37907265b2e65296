// fssim view: the plots (dygraphs), with a cursor at the viewer's time; a click jumps there.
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
      var item = { plot: p, graph: null, el: null, cursor: null };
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
    item.graph = new Dygraph(g, rows(p), {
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
    if (on && !item.graph) this.make(item);
    if (item.el) item.el.hidden = !on;
    if (on) { item.graph.resize(); this.place(item); }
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
