// The assembly's 3-D view (mrr). The scene comes from the data block: each
// part's origin from its parent and the joint that turns it; the pose is
// world = world(parent) * origin * Rz(q), composed here and nowhere else.
(function () {
  "use strict";
  var S = JSON.parse(document.getElementById("scene-data").textContent);
  var canvas = document.getElementById("view3d-canvas");
  var out = document.getElementById("view3d-selftest");
  if (typeof THREE === "undefined") {
    out.textContent = JSON.stringify({ error: "three.min.js did not load" });
    return;
  }
  var renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    out.textContent = JSON.stringify({ error: "no WebGL: " + e.message });
    return;
  }
  renderer.setClearColor(0xffffff, 1);
  var scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  var sun = new THREE.DirectionalLight(0xffffff, 0.9);
  sun.position.set(2, -3, 4);
  scene.add(sun);

  // x to d places; a value that rounds to zero prints without a sign.
  function fixed(x, d) {
    var s = x.toFixed(d);
    return /^-[0.]+$/.test(s) ? s.slice(1) : s;
  }

  function m4(r) {
    var m = new THREE.Matrix4();
    m.set(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], r[9], r[10], r[11], 0, 0, 0, 1);
    return m;
  }
  var colours = { housing: 0xbfbfc7, rotor: 0x40404d, link: 0xd99933 };
  var origins = S.parts.map(function (p) { return m4(p.origin); });
  var meshes = S.parts.map(function (p) {
    if (!p.shape) return null;
    var g;
    if (p.shape === "cylinder") {
      g = new THREE.CylinderGeometry(p.size[0], p.size[0], p.size[1], 40);
      g.rotateX(Math.PI / 2); // three's cylinders run along y, ours along z
    } else {
      g = new THREE.BoxGeometry(p.size[0], p.size[1], p.size[2]);
    }
    g.translate(p.center[0], p.center[1], p.center[2]);
    var mat = new THREE.MeshStandardMaterial({ color: colours[p.material], metalness: 0.2, roughness: 0.6 });
    var mesh = new THREE.Mesh(g, mat);
    mesh.matrixAutoUpdate = false;
    mesh.userData.name = p.name;
    scene.add(mesh);
    return mesh;
  });
  var q = S.joints.map(function () { return 0; });
  var world = S.parts.map(function () { return new THREE.Matrix4(); });

  function pose() {
    var rz = new THREE.Matrix4();
    for (var k = 0; k < S.parts.length; k++) {
      var p = S.parts[k];
      var w = p.parent < 0 ? new THREE.Matrix4() : world[p.parent].clone();
      w.multiply(origins[k]);
      if (p.joint >= 0) w.multiply(rz.makeRotationZ(q[p.joint]));
      world[k] = w;
      if (meshes[k]) {
        meshes[k].matrix.copy(w);
        meshes[k].matrixWorldNeedsUpdate = true;
      }
    }
  }

  // Overlays: the workspace cloud, the task points, the parts meeting at home.
  var stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  function ramp(t) {
    t = Math.min(1, Math.max(0, t));
    var x = t * 4, i = Math.min(3, Math.floor(x)), f = x - i, a = stops[i], b = stops[i + 1];
    return [0, 1, 2].map(function (c) { return (a[c] + (b[c] - a[c]) * f) / 255; });
  }
  var cloud = null;
  if (S.cloud.length) {
    var pos = new Float32Array(S.cloud.length * 3), col = new Float32Array(S.cloud.length * 3);
    S.cloud.forEach(function (c, i) {
      pos.set([c[0], c[1], c[2]], 3 * i);
      col.set(ramp(S.manipulability_max > 0 ? c[3] / S.manipulability_max : 0), 3 * i);
    });
    var cg = new THREE.BufferGeometry();
    cg.setAttribute("position", new THREE.BufferAttribute(pos, 3));
    cg.setAttribute("color", new THREE.BufferAttribute(col, 3));
    cloud = new THREE.Points(cg, new THREE.PointsMaterial({ size: 0.015, vertexColors: true }));
    cloud.visible = false;
    scene.add(cloud);
  }
  document.getElementById("bar-hi").textContent = S.manipulability_max.toPrecision(3);
  var tasks = new THREE.Group();
  S.tasks.forEach(function (t) {
    var s = new THREE.Mesh(new THREE.SphereGeometry(0.02, 16, 12),
      new THREE.MeshBasicMaterial({ color: t.reachable ? 0x22aa22 : 0xdd2222 }));
    s.position.set(t.position[0], t.position[1], t.position[2]);
    tasks.add(s);
  });
  scene.add(tasks);
  function markColliding(on) {
    meshes.forEach(function (m, k) {
      if (!m) return;
      var hit = on && S.colliding.indexOf(S.parts[k].name) >= 0;
      m.material.emissive.setHex(hit ? 0xcc0000 : 0x000000);
    });
  }

  // The floor, z = 0 of the root frame: a 2 m grid of 10 cm squares.
  var grid = new THREE.GridHelper(2, 20, 0x999999, 0xdddddd);
  grid.rotateX(Math.PI / 2);
  scene.add(grid);

  // Camera on a sphere about the model's centre, z up.
  var box = new THREE.Box3();
  pose();
  meshes.forEach(function (m) { if (m) { m.updateMatrixWorld(true); box.expandByObject(m); } });
  // The task points are in view too.
  S.tasks.forEach(function (t) { box.expandByPoint(new THREE.Vector3(t.position[0], t.position[1], t.position[2])); });
  var centre = box.getCenter(new THREE.Vector3());
  var radius = Math.max(0.3, box.getSize(new THREE.Vector3()).length());
  var camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, 0.01, 100);
  camera.up.set(0, 0, 1);
  var view = { az: -0.9, el: 0.45, dist: 1.8 * radius };
  function place() {
    camera.position.set(
      centre.x + view.dist * Math.cos(view.el) * Math.cos(view.az),
      centre.y + view.dist * Math.cos(view.el) * Math.sin(view.az),
      centre.z + view.dist * Math.sin(view.el));
    camera.lookAt(centre);
  }
  function render() {
    place();
    renderer.render(scene, camera);
  }
  var drag = null;
  canvas.addEventListener("pointerdown", function (e) { drag = [e.clientX, e.clientY]; });
  window.addEventListener("pointerup", function () { drag = null; });
  window.addEventListener("pointermove", function (e) {
    if (!drag) return;
    view.az -= (e.clientX - drag[0]) * 0.01;
    view.el = Math.max(-1.5, Math.min(1.5, view.el + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
    render();
  });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    view.dist *= Math.exp(e.deltaY * 0.001);
    render();
  }, { passive: false });

  // One slider per joint, within its range.
  var sliders = document.getElementById("view3d-sliders");
  S.joints.forEach(function (j, i) {
    var row = document.createElement("div");
    var label = document.createElement("label");
    var input = document.createElement("input");
    var value = document.createElement("span");
    input.type = "range";
    input.min = j.lower; input.max = j.upper; input.step = "any"; input.value = 0;
    input.id = "joint-" + i;
    label.textContent = j.name + " ";
    value.textContent = " 0.0 deg";
    input.addEventListener("input", function () {
      q[i] = parseFloat(input.value);
      value.textContent = " " + fixed(q[i] * 180 / Math.PI, 1) + " deg";
      pose();
      render();
    });
    label.appendChild(input);
    label.appendChild(value);
    row.appendChild(label);
    sliders.appendChild(row);
  });
  // A button per reached task point: the sliders go to the screening's
  // solution for it.
  var setQ = function (values) {
    values.forEach(function (v, i) {
      var s = document.getElementById("joint-" + i);
      s.value = v;
      s.dispatchEvent(new Event("input"));
    });
  };
  var taskButtons = document.getElementById("view3d-tasks");
  S.tasks.forEach(function (t) {
    if (!t.q) return;
    var b = document.createElement("button");
    b.textContent = "pose at " + t.name;
    b.addEventListener("click", function () { setQ(t.q); });
    taskButtons.appendChild(b);
  });
  var home = document.createElement("button");
  home.textContent = "home";
  home.addEventListener("click", function () { setQ(S.joints.map(function () { return 0; })); });
  taskButtons.appendChild(home);
  document.getElementById("show-cloud").addEventListener("change", function (e) {
    if (cloud) cloud.visible = e.target.checked;
    render();
  });
  document.getElementById("show-tasks").addEventListener("change", function (e) {
    tasks.visible = e.target.checked;
    render();
  });
  document.getElementById("show-colliding").addEventListener("change", function (e) {
    markColliding(e.target.checked);
    render();
  });
  markColliding(true);
  render();

  // #selftest: the page's composition against the model's poses, and
  // whether the canvas draws something that moving the sliders changes.
  if (location.hash === "#selftest") {
    var gl = renderer.getContext();
    var n = canvas.width * canvas.height, a = new Uint8Array(4 * n), b = new Uint8Array(4 * n);
    gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, a);
    var drawn = 0;
    for (var i = 0; i < n; i++) if (a[4 * i] < 250 || a[4 * i + 1] < 250 || a[4 * i + 2] < 250) drawn++;
    setQ(S.check_q);
    gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, b);
    var changed = 0;
    for (var k = 0; k < n; k++) {
      if (a[4 * k] !== b[4 * k] || a[4 * k + 1] !== b[4 * k + 1] || a[4 * k + 2] !== b[4 * k + 2]) changed++;
    }
    var err = 0;
    S.check_poses.forEach(function (r, k) {
      var e = world[k].elements; // column-major
      for (var row = 0; row < 3; row++) {
        for (var col = 0; col < 4; col++) {
          err = Math.max(err, Math.abs(e[4 * col + row] - r[4 * row + col]));
        }
      }
    });
    // Each task button puts the tool centre point (the last part) on its
    // point, to the screening's IK tolerance.
    var taskErr = null;
    S.tasks.forEach(function (t) {
      if (!t.q) return;
      setQ(t.q);
      var e = world[S.parts.length - 1].elements;
      var d = Math.hypot(e[12] - t.position[0], e[13] - t.position[1], e[14] - t.position[2]);
      taskErr = Math.max(taskErr === null ? 0 : taskErr, d);
    });
    out.textContent = JSON.stringify({ pixels: n, drawn: drawn, changed: changed, fk_error: err, task_error: taskErr, q: q });
  }
})();
