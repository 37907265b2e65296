// fssim view: the live part of the page (a live data source, data_source.js). Each event of the
// feed is decoded and checked like the static data (validate.js), then appended to the frames
// (poses, thrust: the scene draws the plumes from them as on a static page), the plots and the
// 85 deg rule's events (the scene's marks) (a reset replaces them); the oldest frames beyond the
// window are dropped, and the events no mark shows for any more. While
// "follow" is on, the time stays at the newest frame; any seek by the user turns it off.
'use strict';

var FssimLive = (function () {
  var S = FssimSources;
  var PLOT_REFRESH_MS = 500;  // plots redrawn at most twice a second (dygraphs is not cheap)

  // A typed array that grows (doubling) and drops from its front.
  function Store(a) { this.buf = a; this.n = a.length; }
  Store.prototype.push = function (add) {
    if (this.n + add.length > this.buf.length) {
      var b = new this.buf.constructor(Math.max(this.n + add.length, 2 * this.buf.length));
      b.set(this.buf.subarray(0, this.n));
      this.buf = b;
    }
    this.buf.set(add, this.n);
    this.n += add.length;
  };
  Store.prototype.drop = function (k) { this.buf.copyWithin(0, k, this.n); this.n -= k; };
  Store.prototype.view = function () { return this.buf.subarray(0, this.n); };

  var FIELDS = ['t', 'pose', 'site_pos', 'camera_pose', 'thrust'];

  function Feed(viewer, source, cfg) {
    var self = this, f = viewer.frames;
    this.v = viewer;
    this.window = Math.max(2, cfg.window_rows || 12000);
    this.follow = true;
    this.status = 'connected';
    this.events = 0;
    this.resets = 0;
    this.failed = null;
    this.plotsDirty = false;
    this.lastPlotRefresh = -Infinity;
    this.per = { t: 1, pose: 7 * f.bodies.length, site_pos: 3 * f.sites.length,
                 camera_pose: 7 * f.camera_count, thrust: f.thruster_count };
    this.stores = {};
    FIELDS.forEach(function (k) { self.stores[k] = new Store(f[k]); });
    var box = document.getElementById('follow');
    document.getElementById('follow-toggle').hidden = false;
    box.checked = true;
    box.addEventListener('change', function () { self.setFollow(box.checked); });
    this.showStatus();
    viewer.seek(viewer.t1);  // following from the start
    source.subscribe(function (ev) { self.onEvent(ev); });
  }

  Feed.prototype.setFollow = function (on) {
    this.follow = on;
    document.getElementById('follow').checked = on;
    if (on) this.v.seek(this.v.t1);
  };

  Feed.prototype.fail = function (msg) {
    this.failed = msg;
    this.v.fail('The live feed: ' + msg);
  };

  Feed.prototype.onEvent = function (ev) {
    if (this.failed) return;
    if (ev.kind === 'status') this.status = ev.text;
    else if (ev.kind === 'end') this.status = 'ended (the simulation stopped)';
    else if (ev.kind === 'error') return this.fail(ev.text);
    else if (ev.kind === 'chunk' || ev.kind === 'reset') this.take(ev);
    this.showStatus();
  };

  // Decodes and checks an event; returns what is wrong, or null.
  Feed.prototype.check = function (f, plots, ruleEvents, reset) {
    var scene = this.v.data.scene, per = this.per;
    var er = FssimValidate.ruleEvents(ruleEvents);
    if (er) return er;
    if (f.bodies.length * 7 !== per.pose || f.sites.length * 3 !== per.site_pos ||
        f.camera_count * 7 !== per.camera_pose || f.thruster_count !== per.thrust)
      return 'frames of another model (bodies, sites, cameras, thrusters)';
    if (f.t.length) {
      var e = FssimValidate.frames(f, scene);
      if (e) return e;
      var last = this.stores.t.n ? this.stores.t.buf[this.stores.t.n - 1] : -Infinity;
      if (!reset && f.t[0] < last) return 'time goes backwards between events (' + f.t[0] + ' after ' + last + ')';
    }
    for (var i = 0; i < plots.length; ++i) {
      var p = plots[i], ep = FssimValidate.plot(p);
      if (ep) return ep;
      if (!reset && p.t.length && p.t[0] < this.v.plotsView.lastTime(p.id))
        return 'plot "' + p.title + '": time goes backwards between events';
    }
    return null;
  };

  Feed.prototype.take = function (ev) {
    var f, plots, self = this, reset = ev.kind === 'reset';
    try {
      f = S.decodeFrames(ev.frames);
      plots = ev.plots.map(S.decodePlot);
    } catch (e) { return this.fail('an event cannot be decoded: ' + e.message); }
    var err = this.check(f, plots, ev.rule_events, reset);
    if (err) return this.fail(err);
    ++this.events;
    if (reset) {
      ++this.resets;
      FIELDS.forEach(function (k) { self.stores[k].n = 0; });
      this.v.plotsView.reset(plots);
      this.v.scene.ruleEvents = [];
    } else {
      this.v.plotsView.append(plots);
    }
    this.v.scene.addRuleEvents(ev.rule_events, this.window + (this.window >> 2));
    FIELDS.forEach(function (k) { self.stores[k].push(f[k]); });
    this.trim();
    var fr = this.v.frames;
    FIELDS.forEach(function (k) { fr[k] = self.stores[k].view(); });
    this.plotsDirty = true;
    if (!fr.t.length) return;
    this.v.scene.framesChanged();
    this.v.setSpan(fr.t[0], fr.t[fr.t.length - 1], this.follow);
  };

  // The window: beyond a quarter more than window_rows frames, the oldest go.
  Feed.prototype.trim = function () {
    var n = this.stores.t.n, self = this;
    if (n <= this.window + (this.window >> 2)) return;
    var drop = n - this.window;
    FIELDS.forEach(function (k) { self.stores[k].drop(drop * self.per[k]); });
    this.v.plotsView.trimBefore(this.stores.t.buf[0]);
    this.v.scene.dropRuleEventsBefore(this.stores.t.buf[0]);
  };

  // Called every animation frame by the viewer.
  Feed.prototype.tick = function (ts) {
    if (this.plotsDirty && ts - this.lastPlotRefresh >= PLOT_REFRESH_MS) {
      this.v.plotsView.refresh();
      this.v.plotsView.setCursor(this.v.t);
      this.plotsDirty = false;
      this.lastPlotRefresh = ts;
    }
  };

  Feed.prototype.showStatus = function () {
    var el = document.getElementById('live-status'), n = this.stores.t.n;
    document.getElementById('scene-legend').textContent = 'frames: ' + n + ' (live, window ' +
        this.window + ')';
    el.hidden = false;
    el.textContent = 'LIVE: ' + n + ' frames to t = ' +
        (n ? this.stores.t.buf[n - 1].toFixed(2) : '?') + ' s, ' + this.status;
  };

  Feed.prototype.hooks = function () {
    var self = this;
    return function () {
      var n = self.stores.t.n;
      return { frames: n, t0: n ? self.stores.t.buf[0] : null, t1: n ? self.stores.t.buf[n - 1] : null,
               follow: self.follow, events: self.events, resets: self.resets, status: self.status,
               failed: self.failed };
    };
  };

  return { Feed: Feed };
})();
