// fssim view: where the page's data comes from.
//
// The viewer never reads the page's data directly: it asks a data source, an object with
//   kind                      'static' (the run embedded in this page) or 'live' (a running
//                             simulation's feed: `fssim twin ... --view PORT`, LiveServer)
//   load() -> Promise<data>   the whole data object (docs/VIEWER.md, "Data format"): summary,
//                             scene, frames, plots; arrays as base64 little-endian numbers
//   subscribe(listener)       listener(event) is called with later data; a static source never
//                             calls it. A live source calls it with {kind: 'chunk', frames,
//                             plots, rule_events} (to append), {kind: 'reset', frames, plots,
//                             rule_events} (to replace),
//                             {kind: 'end'} and {kind: 'status', text}.
// FssimSources.fromPage() reads the page's embedded data and picks the source: a live page
// embeds the summary and the scene with `live: {events}` (the server-sent event stream).
'use strict';

var FssimSources = (function () {
  function parseEmbedded(elementId) {
    var el = document.getElementById(elementId);
    if (!el) throw new Error('no embedded data (#' + elementId + ')');
    try {
      return JSON.parse(el.textContent);
    } catch (e) {
      throw new Error('the embedded data is not valid JSON: ' + e.message);
    }
  }

  // The run embedded in the page as <script type="application/json" id=...>.
  function embedded(elementId) {
    return {
      kind: 'static',
      load: function () {
        return new Promise(function (resolve) { resolve(parseEmbedded(elementId)); });
      },
      subscribe: function () {},
    };
  }

  // The live feed of `init` (the embedded data of a live page): load() resolves with the first
  // event that holds a frame, merged into `init`; later events go to the listeners (queued until
  // one subscribes). EventSource reconnects by itself; the server then starts with a reset.
  function live(init) {
    var listeners = [], pending = [], first = true, es = null;
    function emit(ev) {
      if (listeners.length) listeners.forEach(function (l) { l(ev); }); else pending.push(ev);
    }
    return {
      kind: 'live',
      load: function () {
        return new Promise(function (resolve, reject) {
          es = new EventSource(init.live.events);
          function take(kind, msg) {
            var ev;
            try { ev = JSON.parse(msg.data); } catch (e) {
              var err = new Error('a live event is not valid JSON: ' + e.message);
              if (first) { es.close(); reject(err); } else emit({ kind: 'error', text: err.message });
              return;
            }
            ev.kind = kind;
            if (first) {
              if (!ev.frames || !(ev.frames.count > 0)) return;  // nothing to draw yet
              first = false;
              var d = Object.assign({}, init, { frames: ev.frames, plots: ev.plots,
                                                rule_events: ev.rule_events || [] });
              resolve(d);
              return;
            }
            emit(ev);
          }
          es.addEventListener('reset', function (m) { take('reset', m); });
          es.addEventListener('chunk', function (m) { take('chunk', m); });
          es.addEventListener('end', function () {
            es.close();
            emit({ kind: 'end' });
            if (first) reject(new Error('the live feed ended before its first state'));
          });
          es.onopen = function () { emit({ kind: 'status', text: 'connected' }); };
          es.onerror = function () {
            if (es.readyState !== EventSource.CLOSED) emit({ kind: 'status', text: 'connection lost, retrying' });
          };
        });
      },
      subscribe: function (l) {
        listeners.push(l);
        pending.splice(0).forEach(l);
      },
    };
  }

  // The page's own source: live when its embedded data says so, else the embedded run.
  function fromPage(elementId) {
    var inner = embedded(elementId), src = { kind: 'static' };
    src.load = function () {
      return inner.load().then(function (d) {
        if (d && d.live && d.live.events) {
          inner = live(d);
          src.kind = 'live';
          return inner.load();
        }
        return d;
      });
    };
    src.subscribe = function (l) { inner.subscribe(l); };
    return src;
  }

  // Base64 little-endian float32 / float64 arrays of the data format.
  function bytes(b64) {
    var s = atob(b64), n = s.length, u = new Uint8Array(n);
    for (var i = 0; i < n; ++i) u[i] = s.charCodeAt(i);
    return u;
  }
  function f32(b64) {
    var u = bytes(b64);
    if (u.length % 4) throw new Error('a float32 array has ' + u.length + ' bytes');
    return new Float32Array(u.buffer);
  }
  function f64(b64) {
    var u = bytes(b64);
    if (u.length % 8) throw new Error('a float64 array has ' + u.length + ' bytes');
    return new Float64Array(u.buffer);
  }

  // The data format's frames and plots with their arrays decoded.
  function decodeFrames(f) {
    return { t: f64(f.t), bodies: f.bodies, sites: f.sites, pose: f32(f.pose),
             site_pos: f32(f.site_pos), camera_pose: f32(f.camera_pose),
             ghost: f.ghost ? f32(f.ghost) : null, camera_count: f.camera_count,
             thruster_count: f.thruster_count || 0,
             thrust: f.thrust ? f32(f.thrust) : new Float32Array(0),
             stride: f.stride, source_rows: f.source_rows };
  }
  function decodePlot(p) {
    return { id: p.id, title: p.title, unit: p.unit, source: p.source, shown: p.shown,
             labels: p.labels, t: f64(p.t), y: p.y.map(f32), source_rows: p.source_rows };
  }

  return { embedded: embedded, live: live, fromPage: fromPage, f32: f32, f64: f64,
           decodeFrames: decodeFrames, decodePlot: decodePlot };
})();
