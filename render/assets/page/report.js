// Draws each chart and records on its element how many data marks Vega drew with a finite
// position and size (data-marks; axes, legends and titles not counted), so that a chart whose
// data draw nothing (e.g. bars from 0 on a log scale) can be told from one that draws.
function hoccCountMarks(root) {
  var n = 0;
  function shown(type, it) {
    if (type === 'rect') return it.width > 0 && it.height > 0 && isFinite(it.x) && isFinite(it.y);
    return isFinite(it.x) && isFinite(it.y);
  }
  (function visit(mark) {  // a mark holds items; a group item holds marks
    (mark.items || []).forEach(function (it) {
      if (mark.marktype === 'group') (it.items || []).forEach(visit);
      else if (mark.role === 'mark' && shown(mark.marktype, it)) n++;
    });
  })(root);
  return n;
}
document.querySelectorAll('script.vl-spec').forEach(function (s) {
  var el = document.getElementById(s.dataset.target);
  vegaEmbed(el, JSON.parse(s.textContent), {renderer: 'canvas', actions: false})
    .then(function (r) {
      el.setAttribute('data-marks', String(hoccCountMarks(r.view.scenegraph().root)));
      el.setAttribute('data-drawn', '1');
    })
    .catch(function (e) { el.textContent = 'chart failed: ' + e; console.error('chart ' + s.dataset.target + ': ' + e); });
});
