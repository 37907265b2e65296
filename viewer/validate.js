// fssim view: checks the data before anything is drawn (the C++ side validated the CSV files;
// this guards against a damaged page or a bad live feed). Returns null or what is wrong.
'use strict';

var FssimValidate = (function () {
  var QUAT_TOL = 1e-3;  // |q| - 1 allowed in float32 poses

  function finiteAll(a, what) {
    for (var i = 0; i < a.length; ++i)
      if (!isFinite(a[i])) return what + ': value ' + i + ' is not a finite number';
    return null;
  }
  function nonDecreasing(t, what) {
    for (var i = 1; i < t.length; ++i)
      if (!(t[i] >= t[i - 1])) return what + ': time goes backwards at sample ' + i +
          ' (' + t[i] + ' after ' + t[i - 1] + ')';
    return null;
  }
  function unitQuats(a, stride, what) {
    for (var i = 0; i + stride <= a.length; i += stride) {
      var n = Math.hypot(a[i + 3], a[i + 4], a[i + 5], a[i + 6]);
      if (Math.abs(n - 1) > QUAT_TOL) return what + ': quaternion ' + (i / stride) +
          ' has norm ' + n.toPrecision(6);
    }
    return null;
  }
  function sized(a, n, what) {
    return a.length === n ? null : what + ': ' + a.length + ' values, expected ' + n;
  }

  // Decoded frames (see FssimViewer): t, pose, sites, cameras, ghost typed arrays.
  function frames(f, scene) {
    var F = f.t.length, nb = f.bodies.length, ns = f.sites.length, nc = scene.cameras.length;
    if (F < 1) return 'frames: none';
    return sized(f.pose, F * nb * 7, 'frames.pose') || sized(f.site_pos, F * ns * 3, 'frames.sites') ||
        sized(f.camera_pose, F * nc * 7, 'frames.cameras') ||
        (f.ghost ? sized(f.ghost, F * 7, 'frames.ghost') : null) ||
        (f.thrust ? sized(f.thrust, F * (f.thruster_count || 0), 'frames.thrust') ||
                    finiteAll(f.thrust, 'frames.thrust') : null) ||
        finiteAll(f.t, 'frames.t') || nonDecreasing(f.t, 'frames.t') ||
        finiteAll(f.pose, 'frames.pose') || unitQuats(f.pose, 7, 'frames.pose') ||
        finiteAll(f.site_pos, 'frames.sites') || finiteAll(f.camera_pose, 'frames.cameras') ||
        (f.ghost ? finiteAll(f.ghost, 'frames.ghost') || unitQuats(f.ghost, 7, 'frames.ghost') : null);
  }

  function plot(p) {
    var what = 'plot "' + p.title + '"';
    if (p.y.length !== p.labels.length) return what + ': ' + p.y.length + ' series for ' +
        p.labels.length + ' labels';
    for (var k = 0; k < p.y.length; ++k) {
      var e = sized(p.y[k], p.t.length, what + ' series ' + p.labels[k]);
      if (e) return e;
    }
    return finiteAll(p.t, what + ' time') || nonDecreasing(p.t, what + ' time');
  }

  // The 85 deg rule's events (summary.json's rule_events, or a live event's): t, link name.
  function ruleEvents(list) {
    if (list === undefined || list === null) return null;
    if (!Array.isArray(list)) return 'rule_events: not a list';
    for (var i = 0; i < list.length; ++i)
      if (!list[i] || !isFinite(list[i].t) || typeof list[i].link !== 'string')
        return 'rule_events: event ' + i + ' has no finite time t or no link name';
    return null;
  }

  function scene(s) {
    if (!s || !Array.isArray(s.bodies) || !Array.isArray(s.geoms) || !Array.isArray(s.cameras))
      return 'scene: bodies, geoms and cameras are missing';
    for (var i = 0; i < s.geoms.length; ++i) {
      var g = s.geoms[i];
      if (!(g.body >= 0 && g.body < s.bodies.length)) return 'scene: geom ' + g.name +
          ' names body ' + g.body;
    }
    return null;
  }

  return { frames: frames, plot: plot, scene: scene, ruleEvents: ruleEvents };
})();
