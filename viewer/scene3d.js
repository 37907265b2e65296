// fssim view: the testbed in 3-D (three.js), posed from the frames MuJoCo computed.
// Every body is a THREE.Group placed at its world pose (MuJoCo's xpos/xquat), holding its
// geoms at their local poses; the named cameras take MuJoCo's camera poses; z is up.
'use strict';

var FssimScene = (function () {
  function colour(rgb) { return new THREE.Color(rgb[0], rgb[1], rgb[2]); }

  // Lambert (lit per vertex): software renderers draw it several times faster than Phong, and
  // a planar scene under a directional sun looks the same (no specular highlights).
  function material(g) {
    var a = g.rgba[3];
    return new THREE.MeshLambertMaterial({ color: colour(g.rgba), transparent: a < 1, opacity: a });
  }

  // A MuJoCo geom as a three.js object in its body's frame.
  function geomObject(g, extent, mat) {
    var s = g.size, obj;
    switch (g.type) {
      case 'box': obj = new THREE.Mesh(new THREE.BoxBufferGeometry(2 * s[0], 2 * s[1], 2 * s[2]), mat); break;
      case 'sphere': obj = new THREE.Mesh(new THREE.SphereBufferGeometry(s[0], 24, 16), mat); break;
      case 'ellipsoid':
        obj = new THREE.Mesh(new THREE.SphereBufferGeometry(1, 24, 16), mat);
        obj.scale.set(s[0], s[1], s[2]);
        break;
      case 'cylinder': {
        var cg = new THREE.CylinderBufferGeometry(s[0], s[0], 2 * s[1], 32);
        cg.rotateX(Math.PI / 2);  // three.js cylinders lie along y, MuJoCo's along z
        obj = new THREE.Mesh(cg, mat);
        break;
      }
      case 'capsule': {
        obj = new THREE.Group();
        var body = new THREE.CylinderBufferGeometry(s[0], s[0], 2 * s[1], 24);
        body.rotateX(Math.PI / 2);
        obj.add(new THREE.Mesh(body, mat));
        [-1, 1].forEach(function (e) {
          var cap = new THREE.Mesh(new THREE.SphereBufferGeometry(s[0], 24, 12), mat);
          cap.position.z = e * s[1];
          obj.add(cap);
        });
        break;
      }
      case 'plane': {
        var w = s[0] > 0 ? 2 * s[0] : 20 * extent, h = s[1] > 0 ? 2 * s[1] : 20 * extent;
        obj = new THREE.Mesh(new THREE.PlaneBufferGeometry(w, h), mat);
        break;
      }
      default: return null;
    }
    obj.position.set(g.pos[0], g.pos[1], g.pos[2]);
    obj.quaternion.set(g.quat[1], g.quat[2], g.quat[3], g.quat[0]);
    obj.name = g.name;
    return obj;
  }

  // A plane (the table) is flat under directional lights, so its Lambert colour is one colour:
  // computed on the CPU (Scene.shadePlanes) and drawn unlit, first and without depth (nothing is
  // below the table): a software renderer shades this largest surface of the view much faster.
  function planeMaterial(g) {
    return new THREE.MeshBasicMaterial({ color: colour(g.rgba), depthTest: false, depthWrite: false });
  }

  function lights(scene, camera, s) {
    var amb = s.headlight.ambient.slice();
    s.lights.forEach(function (l) { for (var k = 0; k < 3; ++k) amb[k] += l.ambient[k]; });
    scene.add(new THREE.AmbientLight(colour(amb), 1));
    var head = new THREE.DirectionalLight(colour(s.headlight.diffuse), 1);  // follows the camera
    head.position.set(0, 0, 1);
    camera.add(head);
    camera.add(head.target);
    head.target.position.set(0, 0, -1);
    s.lights.forEach(function (l) {
      var L;
      if (l.directional) {
        L = new THREE.DirectionalLight(colour(l.diffuse), 1);
        L.position.set(-l.dir[0], -l.dir[1], -l.dir[2]);
      } else {
        L = new THREE.PointLight(colour(l.diffuse), 1);
        L.position.set(l.pos[0], l.pos[1], l.pos[2]);
      }
      scene.add(L);
    });
  }

  // A line that grows along precomputed points (a trail); its points can be replaced (live).
  function trail(rgba) {
    var g = new THREE.BufferGeometry();
    var line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour(rgba) }));
    line.frustumCulled = false;
    return line;
  }
  function setTrailPoints(line, points) {
    var g = line.geometry, a = g.getAttribute('position');
    if (a && a.array.length >= points.length) {
      a.array.set(points);
      a.needsUpdate = true;
    } else {
      var cap = new Float32Array(Math.max(points.length, 2 * (a ? a.array.length : 0)));
      cap.set(points);
      g.setAttribute('position', new THREE.BufferAttribute(cap, 3));
    }
    g.setDrawRange(0, 1);
  }

  // The renders' events (render/scene_decor.hpp, sizes from the scene JSON): a plume per
  // thruster (a bright core in a translucent sheath, ellipsoids along the exhaust from the
  // nozzle, in the base's frame) and a ball over each link's joint for the 85 deg rule.
  function translucent(rgba) {
    return new THREE.MeshBasicMaterial({ color: colour(rgba), transparent: true, opacity: rgba[3], depthWrite: false });
  }
  function addPlumes(self, s, pal) {
    var unit = new THREE.SphereBufferGeometry(1, 16, 12), z = new THREE.Vector3(0, 0, 1);
    self.plumes = (s.thrusters || []).map(function (th) {
      var grp = new THREE.Group();
      grp.name = 'plume_' + th.name;
      grp.position.set(th.pos[0], th.pos[1], th.pos[2]);
      grp.quaternion.setFromUnitVectors(z, new THREE.Vector3(th.exhaust[0], th.exhaust[1], th.exhaust[2]));
      var sheath = new THREE.Mesh(unit, translucent(pal.plume_sheath)), core = new THREE.Mesh(unit, translucent(pal.plume_core));
      grp.add(sheath);
      grp.add(core);
      grp.visible = false;
      self.groups[th.body].add(grp);
      return { name: th.name, group: grp, sheath: sheath, core: core, length: 0 };
    });
  }
  function addRuleMarks(self, s, pal) {
    var m = s.rule_mark, geo = new THREE.SphereBufferGeometry(m.radius, 16, 12), mat = translucent(pal.rule);
    self.ruleEvents = [];
    self.marks = (s.links || []).map(function (l) {
      var ball = new THREE.Mesh(geo, mat);
      ball.name = 'rule_' + l.name;
      ball.visible = false;
      self.scene.add(ball);
      return { name: l.name, body: l.body, ball: ball };
    });
  }

  function Scene(canvas, data, frames) {
    var s = data.scene, self = this;
    this.sceneData = s;
    this.frames = frames;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x20262e);
    // No alpha, no stencil: less for a software renderer and compositor to do per frame.
    this.renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: false, alpha: false,
                                              stencil: false, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(1);
    this.camera = new THREE.PerspectiveCamera(45, 1, s.znear, s.zfar);
    this.camera.up.set(0, 0, 1);
    this.scene.add(this.camera);
    lights(this.scene, this.camera, s);
    this.groups = s.bodies.map(function (b) {
      var grp = new THREE.Group();
      grp.name = b.name;
      if (!b.moving) {
        grp.position.set(b.pos[0], b.pos[1], b.pos[2]);
        grp.quaternion.set(b.quat[1], b.quat[2], b.quat[3], b.quat[0]);
      }
      self.scene.add(grp);
      return grp;
    });
    this.ghost = null;
    var pal = s.palette;  // the offscreen renders' colour table (fssim/render/palette.hpp)
    var ghostMat = new THREE.MeshBasicMaterial({ color: colour(pal.ghost),
        transparent: true, opacity: pal.ghost[3], depthWrite: false, depthTest: false });  // seen through the run
    if (frames.ghost) { this.ghost = new THREE.Group(); this.scene.add(this.ghost); }
    this.planes = [];
    s.geoms.forEach(function (g) {
      if (g.group > 2) return;  // MuJoCo shows geom groups 0-2 by default
      var flat = g.type === 'plane' && !s.bodies[g.body].moving;
      var o = geomObject(g, s.extent, flat ? planeMaterial(g) : material(g));
      if (!o) return;
      if (flat) { o.renderOrder = -1; self.planes.push({ mesh: o, albedo: colour(g.rgba), n: null }); }
      self.groups[g.body].add(o);
      if (self.ghost && g.body === s.base) self.ghost.add(geomObject(g, s.extent, ghostMat));
    });
    this.showPlumes = true;
    addPlumes(this, s, pal);
    addRuleMarks(this, s, pal);
    // A static page's events are its summary's; a live page's come with the feed (live.js).
    this.addRuleEvents(data.live ? data.rule_events : data.summary && data.summary.rule_events);
    this.trails = [];
    this.trailSources = [];  // per trail: [array name, stride, offset] in the frames
    var ib = frames.bodies.indexOf(s.base);
    if (ib >= 0) {
      this.trails.push(trail(pal.base_trail));
      this.trailSources.push(['pose', 7 * frames.bodies.length, 7 * ib]);
    }
    for (var j = 0; j < frames.sites.length; ++j) {
      this.trails.push(trail(pal.ee_trail));
      this.trailSources.push(['site_pos', 3 * frames.sites.length, 3 * j]);
    }
    this.trails.forEach(function (t) { self.scene.add(t); });
    this.controls = new THREE.OrbitControls(this.camera, canvas);
    this.controls.target.set(s.center[0], s.center[1], s.center[2]);
    this.cameraIndex = -1;  // -1: free (orbit), else a model camera
    this.center = new THREE.Vector3(s.center[0], s.center[1], s.center[2]);
    this.extent = s.extent;
    this.controls.addEventListener('start', function () {
      if (self.cameraIndex < 0) return;
      self.useCamera(-1);  // dragging in a model camera leaves it for the free camera
      if (self.onFree) self.onFree();
    });
    this.controls.addEventListener('change', function () { self.dirty = true; });
    this._qa = new THREE.Quaternion(); this._qb = new THREE.Quaternion();
    this.t = frames.t[0];
    this.dirty = true;  // drawn only when something changed
    this.framesChanged();
  }

  // The trails' points from the frames (again after a live feed changed them).
  Scene.prototype.framesChanged = function () {
    var f = this.frames, F = f.t.length;
    for (var j = 0; j < this.trails.length; ++j) {
      var src = this.trailSources[j], a = f[src[0]], pts = new Float32Array(F * 3);
      for (var i = 0; i < F; ++i)
        for (var k = 0; k < 3; ++k) pts[3 * i + k] = a[i * src[1] + src[2] + k];
      setTrailPoints(this.trails[j], pts);
    }
    this.setTime(this.t);
  };

  // Frame i and weight w with t between frames i and i+1.
  Scene.prototype.bracket = function (t) {
    var ft = this.frames.t, n = ft.length;
    if (n === 1 || t <= ft[0]) return [0, 0];
    if (t >= ft[n - 1]) return [n - 1, 0];
    var lo = 0, hi = n - 1;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (ft[mid] <= t) lo = mid; else hi = mid; }
    var dt = ft[lo + 1] - ft[lo];
    return [lo, dt > 0 ? (t - ft[lo]) / dt : 0];
  };

  // Sets obj's pose from a 7-float pose array at (i, w): lerp position, slerp rotation.
  Scene.prototype.pose = function (obj, a, off, stride, i, w) {
    var p = off + i * stride;
    this._qa.set(a[p + 4], a[p + 5], a[p + 6], a[p + 3]);
    if (w > 0) {
      var q = p + stride;
      obj.position.set(a[p] + w * (a[q] - a[p]), a[p + 1] + w * (a[q + 1] - a[p + 1]),
                       a[p + 2] + w * (a[q + 2] - a[p + 2]));
      this._qb.set(a[q + 4], a[q + 5], a[q + 6], a[q + 3]);
      THREE.Quaternion.slerp(this._qa, this._qb, obj.quaternion, w);
    } else {
      obj.position.set(a[p], a[p + 1], a[p + 2]);
      obj.quaternion.copy(this._qa);
    }
  };

  Scene.prototype.setTime = function (t) {
    var f = this.frames, bw = this.bracket(t), i = bw[0], w = bw[1], nb = f.bodies.length;
    this.t = t;
    this.dirty = true;
    for (var k = 0; k < nb; ++k) this.pose(this.groups[f.bodies[k]], f.pose, 7 * k, 7 * nb, i, w);
    if (this.ghost) this.pose(this.ghost, f.ghost, 0, 7, i, w);
    for (var j = 0; j < this.trails.length; ++j) this.trails[j].geometry.setDrawRange(0, i + 1);
    this.setPlumes(i);
    this.setRuleMarks(t);
    if (this.cameraIndex >= 0) {
      var nc = this.frames.camera_count;
      this.pose(this.camera, f.camera_pose, 7 * this.cameraIndex, 7 * nc, i, w);
    }
  };

  // Plumes as the state row at or before the time (frame i) records the thrust, as the renders.
  Scene.prototype.setPlumes = function (i) {
    var f = this.frames, n = f.thruster_count || 0, pl = this.sceneData.plume;
    for (var k = 0; k < this.plumes.length; ++k) {
      var T = k < n && f.thrust.length >= (i + 1) * n ? f.thrust[i * n + k] : 0, p = this.plumes[k];
      p.length = T > pl.min_thrust ? pl.meters_per_newton * T : 0;
      p.group.visible = this.showPlumes && p.length > 0;
      if (!(p.length > 0)) continue;
      var r = pl.radius0 + pl.spread * p.length, cr = pl.core_width * r, cl = pl.core_length * p.length;
      p.sheath.scale.set(r, r, 0.5 * p.length);
      p.sheath.position.set(0, 0, 0.5 * p.length);
      p.core.scale.set(cr, cr, cl);
      p.core.position.set(0, 0, cl);
    }
  };

  // The 85 deg rule's events as summary.json lists them (t [s], link name), appended in time
  // order; the oldest beyond `max` go. setTime draws them.
  Scene.prototype.addRuleEvents = function (list, max) {
    var links = this.sceneData.links || [], ev = this.ruleEvents;
    (list || []).forEach(function (e) {
      ev.push({ t: e.t, link: links.findIndex(function (l) { return l.name === e.link; }) });
    });
    if (max !== undefined && ev.length > max) ev.splice(0, ev.length - max);
  };
  // Forgets the events a mark no longer shows for at time t0 and after (a live window's start).
  Scene.prototype.dropRuleEventsBefore = function (t0) {
    var secs = this.sceneData.rule_mark.seconds, ev = this.ruleEvents, k = 0;
    while (k < ev.length && ev[k].t < t0 - secs) ++k;
    ev.splice(0, k);
  };

  // A link's ball shows for rule_mark.seconds after its last rule event at or before t.
  Scene.prototype.setRuleMarks = function (t) {
    var last = this.marks.map(function () { return -Infinity; }), secs = this.sceneData.rule_mark.seconds;
    this.ruleEvents.forEach(function (e) { if (e.link >= 0 && e.t <= t + 1e-9) last[e.link] = Math.max(last[e.link], e.t); });
    for (var k = 0; k < this.marks.length; ++k) {
      var mk = this.marks[k], on = t - last[k] < secs;
      mk.ball.visible = on;
      if (on) mk.ball.position.copy(this.groups[mk.body].position).add(new THREE.Vector3(0, 0, this.sceneData.rule_mark.lift));
    }
  };

  Scene.prototype.useCamera = function (index, fovy) {
    this.cameraIndex = index;
    if (index >= 0) { this.camera.fov = fovy; this.camera.updateProjectionMatrix(); this.setTime(this.t); return; }
    // Free: orbit about a point in front of the current view.
    var dir = new THREE.Vector3(0, 0, -1).applyQuaternion(this.camera.quaternion);
    var d = this.center.clone().sub(this.camera.position).dot(dir);
    if (!(d > 0.1 * this.extent)) d = 2 * this.extent;
    this.controls.target.copy(this.camera.position).addScaledVector(dir, d);
    this.controls.update();
  };

  Scene.prototype.resize = function () {
    var c = this.renderer.domElement, w = c.clientWidth, h = c.clientHeight;
    if (c.width !== w || c.height !== h) {
      this.renderer.setSize(w, h, false);
      this.camera.aspect = w / Math.max(1, h);
      this.camera.updateProjectionMatrix();
      this.dirty = true;
    }
  };

  // Lambert on each plane: albedo (ambient + sum of directional lights' colour (n . l)), the
  // headlight's l being the camera's +z; as three.js's own Lambert (no physically correct lights).
  Scene.prototype.shadePlanes = function () {
    var s = this.sceneData, head = new THREE.Vector3(0, 0, 1).applyQuaternion(this.camera.quaternion);
    this.planes.forEach(function (p) {
      if (!p.n) { p.mesh.updateMatrixWorld(true); p.n = new THREE.Vector3(0, 0, 1).transformDirection(p.mesh.matrixWorld); }
      var e = s.headlight.ambient.slice(), hd = Math.max(0, p.n.dot(head));
      for (var k = 0; k < 3; ++k) e[k] += hd * s.headlight.diffuse[k];
      s.lights.forEach(function (l) {
        var d = new THREE.Vector3(-l.dir[0], -l.dir[1], -l.dir[2]).normalize();
        var nl = l.directional ? Math.max(0, p.n.dot(d)) : 0;
        for (var k = 0; k < 3; ++k) e[k] += l.ambient[k] + nl * l.diffuse[k];
      });
      p.mesh.material.color.setRGB(p.albedo.r * e[0], p.albedo.g * e[1], p.albedo.b * e[2]);
    });
  };

  Scene.prototype.render = function () {
    this.resize();
    if (this.cameraIndex < 0) this.controls.update();
    if (!this.dirty) return;
    this.shadePlanes();
    this.renderer.render(this.scene, this.camera);
    this.dirty = false;
  };

  return { Scene: Scene };
})();
