// The leaderboard page (render/report_index.h): the last column's paths become links to each
// report, a click on a column header sorts the rows by it (numbers as numbers, "-" last; the first
// click sorts descending, the next ascending), and the data-profile menu shows only the rows of one
// profile.
(function () {
  var table = document.getElementById('table-leaderboard');
  var head = table.tHead.rows[0].cells, body = table.tBodies[0];
  var col = function (name) {
    for (var i = 0; i < head.length; ++i) if (head[i].textContent === name) return i;
    return -1;
  };
  var report = col('report'), data = col('data');
  Array.prototype.forEach.call(body.rows, function (r) {
    var c = r.cells[report], a = document.createElement('a');
    a.href = c.textContent;
    a.textContent = c.textContent;
    c.textContent = '';
    c.appendChild(a);
  });
  var key = function (r, i) {
    var t = r.cells[i].textContent, v = parseFloat(t);
    return isFinite(v) && /^-?[0-9.]+$/.test(t.trim()) ? v : t === '-' ? null : t;
  };
  var order = {};
  Array.prototype.forEach.call(head, function (h, i) {
    h.addEventListener('click', function () {
      var desc = order[i] = !order[i], dir = desc ? 1 : -1;
      var rows = Array.prototype.slice.call(body.rows);
      rows.sort(function (a, b) {
        var x = key(a, i), y = key(b, i);
        if (x === null || y === null) return x === y ? 0 : x === null ? 1 : -1;
        if (typeof x === 'number' && typeof y === 'number') return dir * (y - x);
        return dir * String(y).localeCompare(String(x));
      });
      rows.forEach(function (r) { body.appendChild(r); });
      table.setAttribute('data-sorted', h.textContent + (desc ? ' descending' : ' ascending'));
    });
  });
  var menu = document.getElementById('profile');
  menu.addEventListener('change', function () {
    var shown = 0;
    Array.prototype.forEach.call(body.rows, function (r) {
      var keep = menu.value === '*' || r.cells[data].textContent === (menu.value || '-');
      r.style.display = keep ? '' : 'none';
      shown += keep;
    });
    table.setAttribute('data-shown', String(shown));
  });
  table.setAttribute('data-shown', String(body.rows.length));
})();
