// The gallery's 3D viewer (render/report_viewer.h). "Open" loads the bundled three.js
// (assets/three.min.js, assets/OrbitControls.js) and the frame's voxels script, then draws the
// chosen layer as one instanced mesh of cubes per id. Only voxels with a face towards a voxel the
// layer does not draw are instanced: the others cannot be seen. Drag to rotate, wheel to zoom,
// right-drag to pan; a checkbox per id shows or hides it. The viewer element records data-drawn,
// data-layer, data-voxels (the layer's voxel count, as in the file) and data-instances.
var hoccViewer = (function () {
  var frames = {}, waiting = {}, three = null;
  function load(src) {
    return new Promise(function (ok, fail) {
      var s = document.createElement('script');
      s.src = src;
      s.onload = ok;
      s.onerror = function () { fail(new Error('failed to load ' + src)); };
      document.head.appendChild(s);
    });
  }
  function loadThree() {
    if (!three) three = load('assets/three.min.js').then(function () { return load('assets/OrbitControls.js'); });
    return three;
  }
  function frameData(stem, src) {
    if (frames[stem]) return Promise.resolve(frames[stem]);
    return new Promise(function (ok, fail) {
      waiting[stem] = function () { ok(frames[stem]); };
      load(src).catch(fail);
    });
  }
  // (value, count) byte pairs, base64: report_viewer.cpp's rle_base64.
  function decode(b64, n) {
    var bin = atob(b64), out = new Uint8Array(n), o = 0;
    for (var i = 0; i + 1 < bin.length; i += 2) {
      var c = bin.charCodeAt(i + 1);
      out.fill(bin.charCodeAt(i), o, o + c);
      o += c;
    }
    if (o !== n) throw new Error('a layer holds ' + o + ' voxels, the grid ' + n);
    return out;
  }
  function build(el, f) {
    var X = f.dims[0], Y = f.dims[1], Z = f.dims[2], n = X * Y * Z, v = f.voxel_m, lo = f.min_m;
    var layers = f.layers.map(function (l) {
      return {name: l.name, ids: decode(l.ids, n), palette: l.palette, voxels: l.voxels};
    });
    el.textContent = '';
    var bar = document.createElement('div');
    bar.className = 'viewer-bar';
    var select = document.createElement('select');
    layers.forEach(function (l, i) {
      var o = document.createElement('option');
      o.value = String(i);
      o.textContent = l.name + ' (' + l.voxels + ' voxels)';
      select.appendChild(o);
    });
    var legend = document.createElement('div');
    legend.className = 'viewer-legend';
    bar.appendChild(select);
    bar.appendChild(document.createTextNode(' drag: rotate, wheel: zoom, right-drag: pan'));
    el.appendChild(bar);
    var W = Math.max(320, el.clientWidth || 800), H = Math.round(W * 9 / 16);
    var renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(W, H);
    renderer.setClearColor(0xffffff, 1);
    el.appendChild(renderer.domElement);
    el.appendChild(legend);
    var scene = new THREE.Scene();
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    var sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(-0.4, -0.7, 1.0);
    scene.add(sun);
    // The ego frame: x forward, y left, z up; the view starts behind and above the robot.
    var camera = new THREE.PerspectiveCamera(50, W / H, 0.05, 500);
    camera.up.set(0, 0, 1);
    camera.position.set(-10, -5, 8);
    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.set(0, 0, lo[2] + Z * v / 2);
    controls.update();
    function render() { renderer.render(scene, camera); }
    controls.addEventListener('change', render);
    var box = new THREE.BoxGeometry(v, v, v), group = null;
    function show(li) {
      var L = layers[li], ids = L.ids, drawn = new Uint8Array(256), per = {}, counts = {};
      L.palette.forEach(function (p) { drawn[p[0]] = 1; per[p[0]] = []; counts[p[0]] = 0; });
      var YZ = Y * Z;
      for (var i = 0; i < X; ++i)
        for (var j = 0; j < Y; ++j)
          for (var k = 0; k < Z; ++k) {
            var idx = i * YZ + j * Z + k, id = ids[idx];
            if (!drawn[id]) continue;
            ++counts[id];
            if (i === 0 || j === 0 || k === 0 || i === X - 1 || j === Y - 1 || k === Z - 1 || !drawn[ids[idx - YZ]] ||
                !drawn[ids[idx + YZ]] || !drawn[ids[idx - Z]] || !drawn[ids[idx + Z]] || !drawn[ids[idx - 1]] ||
                !drawn[ids[idx + 1]])
              per[id].push(idx);
          }
      if (group) {
        scene.remove(group);
        group.children.forEach(function (m) { m.material.dispose(); m.dispose(); });
      }
      group = new THREE.Group();
      legend.textContent = '';
      var instances = 0, m = new THREE.Matrix4();
      L.palette.forEach(function (p) {
        var list = per[p[0]];
        if (!counts[p[0]]) return;
        var c = p[2], mat = new THREE.MeshLambertMaterial({color: new THREE.Color(c[0] / 255, c[1] / 255, c[2] / 255)});
        var mesh = new THREE.InstancedMesh(box, mat, list.length);
        list.forEach(function (idx, q) {
          var k = idx % Z, j = Math.floor(idx / Z) % Y, i = Math.floor(idx / YZ);
          m.makeTranslation(lo[0] + (i + 0.5) * v, lo[1] + (j + 0.5) * v, lo[2] + (k + 0.5) * v);
          mesh.setMatrixAt(q, m);
        });
        instances += list.length;
        group.add(mesh);
        var label = document.createElement('label'), cb = document.createElement('input'), sw = document.createElement('span');
        cb.type = 'checkbox';
        cb.checked = true;
        cb.addEventListener('change', function () { mesh.visible = cb.checked; render(); });
        sw.className = 'swatch';
        sw.style.background = 'rgb(' + c[0] + ',' + c[1] + ',' + c[2] + ')';
        label.appendChild(cb);
        label.appendChild(sw);
        label.appendChild(document.createTextNode(p[1] + ' (' + counts[p[0]] + ')'));
        legend.appendChild(label);
      });
      scene.add(group);
      el.setAttribute('data-layer', L.name);
      el.setAttribute('data-voxels', String(L.voxels));
      el.setAttribute('data-instances', String(instances));
      render();
    }
    select.addEventListener('change', function () { show(+select.value); });
    show(0);
    el.setAttribute('data-drawn', '1');
  }
  function open(el) {
    var stem = el.id.slice('viewer-'.length);
    el.querySelector('button').disabled = true;
    return loadThree()
      .then(function () { return frameData(stem, el.getAttribute('data-src')); })
      .then(function (f) { build(el, f); })
      .catch(function (e) { el.textContent = '3D view failed: ' + e; console.error('viewer ' + stem + ': ' + e); });
  }
  document.querySelectorAll('div.viewer').forEach(function (el) {
    el.querySelector('button').addEventListener('click', function () { open(el); });
  });
  return {add: function (stem, f) { frames[stem] = f; if (waiting[stem]) waiting[stem](); }, open: open};
})();
