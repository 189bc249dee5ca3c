document.querySelectorAll('script.vl-spec').forEach(function (s) {
  var el = document.getElementById(s.dataset.target);
  vegaEmbed(el, JSON.parse(s.textContent), {renderer: 'canvas', actions: false})
    .then(function () { el.setAttribute('data-drawn', '1'); })
    .catch(function (e) { el.textContent = 'chart failed: ' + e; console.error('chart ' + s.dataset.target + ': ' + e); });
});
