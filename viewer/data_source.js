// fssim view: where the page's data comes from.
//
// The viewer never reads the page's data directly: it asks a data source, an object with
//   kind                      'static' (the run embedded in this page) or, later, 'live'
//   load() -> Promise<data>   the whole data object (docs/VIEWER.md, "Data format"): summary,
//                             scene, frames, plots; arrays as base64 little-endian numbers
//   subscribe(listener)       listener(chunk) is called with later data; a static source never
//                             calls it. A live source (the twin's `--view PORT`, over server-sent
//                             events or a WebSocket) would send the scene and summary first, then
//                             chunks {frames: {...}, plots: [...]} with the same fields as the
//                             static data, for the viewer to append.
// So a live feed plugs in as another source object passed to FssimViewer.start().
'use strict';

var FssimSources = (function () {
  // The run embedded in the page as <script type="application/json" id=...>.
  function embedded(elementId) {
    return {
      kind: 'static',
      load: function () {
        return new Promise(function (resolve, reject) {
          var el = document.getElementById(elementId);
          if (!el) { reject(new Error('no embedded data (#' + elementId + ')')); return; }
          try {
            resolve(JSON.parse(el.textContent));
          } catch (e) {
            reject(new Error('the embedded data is not valid JSON: ' + e.message));
          }
        });
      },
      subscribe: function () {},
    };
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

  return { embedded: embedded, f32: f32, f64: f64 };
})();
