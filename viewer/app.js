// fssim view: the page. Takes its data from a data source (data_source.js), checks it
// (validate.js), builds the 3-D scene (scene3d.js) and the plots (plots.js), and runs the
// timeline: slider, play/pause, speed, cameras, trails, ghost; a live source's later events go to
// live.js. window.fssimViewer is the page's handle, also used by the browser tests (tests/view/).
'use strict';

var FssimViewer = (function () {
  var S = FssimSources;
  function $(id) { return document.getElementById(id); }

  function showError(msg) {
    var b = $('error-banner');
    b.textContent = msg;
    b.hidden = false;
    $('main').classList.add('failed');
    document.querySelectorAll('#controls input, #controls select, #controls button')
        .forEach(function (e) { e.disabled = true; });
    document.title = 'fssim view: error';
  }

  function esc(v) {
    if (v === null || v === undefined) return '';
    if (typeof v === 'number') return String(Number(v.toPrecision(6)));
    if (typeof v !== 'object') return String(v);
    return JSON.stringify(v);
  }

  // summary.json flattened to rows: nested objects as a.b, arrays of objects by their link name
  // (or index): links[A].peak_torque.
  function flatten(v, key, out) {
    if (v === null || typeof v !== 'object') { out.push([key, v]); return out; }
    if (Array.isArray(v)) {
      if (v.every(function (x) { return x === null || typeof x !== 'object'; })) { out.push([key, v.join(', ')]); return out; }
      v.forEach(function (x, i) { flatten(x, key + '[' + (x && x.link !== undefined ? x.link : i) + ']', out); });
      return out;
    }
    Object.keys(v).forEach(function (k) { if (k !== 'link') flatten(v[k], key ? key + '.' + k : k, out); });
    return out;
  }

  function rowsTable(rows) {
    var tbl = document.createElement('table');
    rows.forEach(function (f) {
      var tr = document.createElement('tr'), a = document.createElement('td'), b = document.createElement('td');
      a.textContent = f[0];
      b.textContent = esc(f[1]);
      tr.appendChild(a);
      tr.appendChild(b);
      tbl.appendChild(tr);
    });
    return tbl;
  }

  // The summary: the key figures, then every field of summary.json, then what drew the page.
  var KEY = ['scenario', 'testbed', 'bearing', 'seed', 'duration', 't_end', 'complete', 'error',
             'base.drift.x', 'base.drift.y', 'base.drift.yaw', 'com_drift', 'captures'];
  function summaryTable(data) {
    var s = data.summary || {}, all = flatten(s, '', []);
    var key = KEY.map(function (k) { return all.find(function (f) { return f[0] === k; }); })
        .filter(function (f) { return f && f[1] !== null; });
    var body = $('summary-body');
    body.appendChild(rowsTable(key));
    var more = document.createElement('details'), sm = document.createElement('summary');
    sm.textContent = 'all fields of summary.json, versions';
    more.appendChild(sm);
    more.appendChild(rowsTable(all.concat(flatten(data.viewer || {}, 'viewer', []))));
    body.appendChild(more);
    $('run-title').textContent = (s.scenario || '?') + ' on ' + (s.testbed || '?');
    $('run-sub').textContent = 'bearing ' + esc(s.bearing) + ', seed ' + esc(s.seed) +
        (s.t_end !== undefined ? ', ' + esc(s.t_end) + ' s' : '') +
        (s.complete === false ? ' (INCOMPLETE: ' + esc(s.error) + ')' : '');
  }

  function Viewer(data) {
    this.data = data;
    this.t = 0;
    this.playing = false;
    this.speed = 1;
    this.frameTimes = null;  // rAF timestamps while measuring
  }

  // Decodes and checks everything; returns what is wrong, or null.
  Viewer.prototype.prepare = function () {
    var d = this.data;
    if (!d || d.format !== 'fssim-view/1') return 'not fssim view data (format ' + (d && d.format) + ')';
    try {
      this.frames = S.decodeFrames(d.frames);
      this.plots = d.plots.map(S.decodePlot);
    } catch (e) { return 'the page data cannot be decoded: ' + e.message; }
    var e1 = FssimValidate.scene(d.scene) || FssimValidate.frames(this.frames, d.scene) ||
        FssimValidate.ruleEvents(d.live ? d.rule_events : d.summary && d.summary.rule_events);
    if (e1) return e1;
    for (var i = 0; i < this.plots.length; ++i) {
      var e2 = FssimValidate.plot(this.plots[i]);
      if (e2) return e2;
    }
    return null;
  };

  Viewer.prototype.build = function () {
    var self = this, d = this.data, f = this.frames;
    this.t0 = f.t[0];
    this.t1 = f.t[f.t.length - 1];
    this.scene = new FssimScene.Scene($('scene-canvas'), d, f);
    var sel = $('camera');
    d.scene.cameras.forEach(function (c, i) {
      var o = document.createElement('option');
      o.value = String(i);
      o.textContent = c.name;
      sel.appendChild(o);
    });
    var initial = d.scene.cameras.findIndex(function (c) { return c.name === 'oblique'; });
    this.setCamera(initial >= 0 ? d.scene.cameras[initial].name : 'free');
    this.scene.onFree = function () { sel.value = 'free'; };
    sel.addEventListener('change', function () { self.setCamera(sel.value === 'free' ? 'free' : d.scene.cameras[+sel.value].name); });
    this.plotsView = new FssimPlots.Plots($('plots'), $('plot-list'), this.plots, function (t) { self.userSeek(t); });
    $('slider').addEventListener('input', function () { self.userSeek(self.t0 + (self.t1 - self.t0) * $('slider').value / 1000, true); });
    $('play').addEventListener('click', function () { self.setPlaying(!self.playing); });
    $('speed').addEventListener('change', function () { self.speed = +$('speed').value; });
    $('show-trails').addEventListener('change', function () {
      self.scene.trails.forEach(function (t) { t.visible = $('show-trails').checked; });
      self.scene.dirty = true;
    });
    if (this.scene.ghost) {
      $('ghost-toggle').hidden = false;
      $('show-ghost').addEventListener('change', function () { self.scene.ghost.visible = $('show-ghost').checked; self.scene.dirty = true; });
    }
    document.addEventListener('keydown', function (e) {
      if (e.key === ' ' && e.target.tagName !== 'INPUT' && e.target.tagName !== 'SELECT') { e.preventDefault(); self.setPlaying(!self.playing); }
    });
    var legend = 'frames: ' + f.t.length + (f.stride > 1 ? ' (1 per ' + f.stride + ' state rows)' : '');
    if (f.ghost) legend += ' | ghost: ' + d.viewer.ghost;
    $('scene-legend').textContent = legend;
    this.seek(this.t0);
    this.fromHash();
    this.last = null;
    requestAnimationFrame(function (ts) { self.tick(ts); });
  };

  // A link can name a view: view.html#t=10&camera=top&play=1.
  Viewer.prototype.fromHash = function () {
    var h = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      var p = kv.split('=');
      if (p[0]) h[decodeURIComponent(p[0])] = decodeURIComponent(p[1] || '');
    });
    if (h.camera) this.setCamera(h.camera);
    if (h.t !== undefined && isFinite(+h.t)) this.seek(+h.t);
    if (h.play === '1') this.setPlaying(true);
  };

  Viewer.prototype.tick = function (ts) {
    var self = this;
    if (this.failed) return;
    if (this.frameTimes) this.frameTimes.push(ts);
    if (this.live) this.live.tick(ts);
    if (this.playing && this.last !== null) {
      var t = this.t + this.speed * (ts - this.last) / 1000;
      if (t >= this.t1) { t = this.t1; this.setPlaying(false); if (this.live) this.live.setFollow(true); }
      this.seek(t);
    }
    this.last = ts;
    this.scene.render();
    requestAnimationFrame(function (x) { self.tick(x); });
  };

  // A seek the user asked for (slider, plot click): a live page stops following the feed.
  Viewer.prototype.userSeek = function (t, fromSlider) {
    if (this.live && this.live.follow) this.live.setFollow(false);
    this.seek(t, fromSlider);
  };

  // The time span grew or moved (live feed): the slider maps onto the new span.
  Viewer.prototype.setSpan = function (t0, t1, follow) {
    this.t0 = t0;
    this.t1 = t1;
    this.seek(follow && !this.playing ? t1 : this.t);
  };

  // What the page found wrong after it was drawn (a bad live event): said, nothing more drawn.
  Viewer.prototype.fail = function (msg) {
    this.failed = msg;
    this.setPlaying(false);
    showError(msg);
    if (window.fssimViewer) window.fssimViewer.error = msg;
  };

  Viewer.prototype.seek = function (t, fromSlider) {
    t = Math.min(this.t1, Math.max(this.t0, t));
    this.t = t;
    this.scene.setTime(t);
    this.plotsView.setCursor(t);
    if (!fromSlider) $('slider').value = String(Math.round(1000 * (t - this.t0) / Math.max(1e-12, this.t1 - this.t0)));
    $('time-label').textContent = 't = ' + t.toFixed(3) + ' s';
  };

  Viewer.prototype.setPlaying = function (on) {
    if (on && this.t >= this.t1) this.seek(this.t0);
    this.playing = on;
    this.last = null;
    $('play').textContent = on ? 'Pause' : 'Play';
  };

  Viewer.prototype.setCamera = function (name) {
    var cams = this.data.scene.cameras, i = cams.findIndex(function (c) { return c.name === name; });
    this.scene.useCamera(i, i >= 0 ? cams[i].fovy : 45);
    $('camera').value = i >= 0 ? String(i) : 'free';
  };

  // --- Hooks for the browser tests and the frame-rate measurement ------------------------------
  Viewer.prototype.hooks = function () {
    var self = this;
    return {
      ready: true,
      time: function () { return self.t; },
      span: function () { return [self.t0, self.t1]; },
      seek: function (t) { self.seek(t); self.scene.render(); return self.t; },
      play: function (speed) { if (speed) self.speed = speed; self.setPlaying(true); },
      pause: function () { self.setPlaying(false); },
      setCamera: function (n) { self.setCamera(n); self.scene.render(); },
      // Camera matrices (column-major, three.js) and the canvas rectangle in CSS pixels.
      camera: function () {
        self.scene.dirty = true;
        self.scene.render();
        var c = self.scene.camera, r = self.scene.renderer.domElement.getBoundingClientRect();
        return { projection: Array.from(c.projectionMatrix.elements),
                 view: Array.from(c.matrixWorldInverse.elements),
                 rect: [r.left, r.top, r.width, r.height] };
      },
      setBodyVisible: function (name, on) {
        self.scene.groups.forEach(function (g) { if (g.name === name) g.visible = on; });
        self.scene.dirty = true;
        self.scene.render();
      },
      // The plumes drawn now (thruster name, length [m]) and the links whose rule marker shows.
      // At time t when given (the scene only: seek draws it).
      plumes: function (t) {
        if (t !== undefined) self.scene.setTime(t);
        return self.scene.plumes.filter(function (p) { return p.group.visible; })
            .map(function (p) { return { name: p.name, length: p.length }; });
      },
      setPlumesVisible: function (on) {
        self.scene.showPlumes = on;
        self.scene.setTime(self.t);
        self.scene.render();
      },
      ruleMarks: function () {
        return self.scene.marks.filter(function (m) { return m.ball.visible; }).map(function (m) { return m.name; });
      },
      cursors: function () {
        return self.plotsView.items.filter(function (it) { return it.graph && !it.el.hidden; }).map(function (it) {
          var r = it.graphEl.getBoundingClientRect();
          return { id: it.plot.id, cursorX: it.cursorX - it.graphEl.offsetLeft,
                   expectedX: it.graph.toDomXCoord(self.t), rect: [r.left, r.top, r.width, r.height],
                   xrange: it.graph.xAxisRange() };
        });
      },
      // Plays from the start for `ms` and resolves with the rAF timestamps' statistics.
      measureFrames: function (ms, speed) {
        return new Promise(function (resolve) {
          self.seek(self.t0);
          self.speed = speed || 1;
          self.frameTimes = [];
          self.setPlaying(true);
          setTimeout(function () {
            var ts = self.frameTimes;
            self.frameTimes = null;
            self.setPlaying(false);
            var dts = [];
            for (var i = 1; i < ts.length; ++i) dts.push(ts[i] - ts[i - 1]);
            dts.sort(function (a, b) { return a - b; });
            var span = ts.length > 1 ? ts[ts.length - 1] - ts[0] : 0;
            resolve({ frames: ts.length, ms: span, fps: span > 0 ? 1000 * (ts.length - 1) / span : 0,
                      median_ms: dts.length ? dts[dts.length >> 1] : 0,
                      p95_ms: dts.length ? dts[Math.floor(0.95 * (dts.length - 1))] : 0,
                      width: self.scene.renderer.domElement.width,
                      height: self.scene.renderer.domElement.height });
          }, ms);
        });
      },
      validate: { frames: FssimValidate.frames, plot: FssimValidate.plot },
      // World position of a body as drawn now (x, y, z).
      bodyPosition: function (name) {
        var g = self.scene.groups.find(function (x) { return x.name === name; });
        return g ? [g.position.x, g.position.y, g.position.z] : null;
      },
      live: self.live ? self.live.hooks() : null,
    };
  };

  function start(source) {
    window.fssimViewer = { ready: false, error: null };
    return source.load().then(function (data) {
      var v = new Viewer(data);
      if (data && data.summary) summaryTable(data);
      if (data && data.notices && data.notices.length) { $('notices').textContent = data.notices.join('\n'); $('notices').hidden = false; }
      var err = v.prepare();
      if (err) { showError('Cannot show this run: ' + err); window.fssimViewer = { ready: true, error: err }; return; }
      v.build();
      if (source.kind === 'live') v.live = new FssimLive.Feed(v, source, data.live);
      window.fssimViewer = v.hooks();
    }).catch(function (e) {
      showError('Cannot show this run: ' + e.message);
      window.fssimViewer = { ready: true, error: e.message };
    });
  }

  return { start: start };
})();

FssimViewer.start(FssimSources.fromPage('fssim-data'));
