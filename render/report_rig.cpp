// The report's "Sensor coverage" section: a `hocc rig-coverage` output folder (docs/RIG.md).
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/names.h"
#include "data/rig/coverage_files.h"
#include "render/report_page.h"
#include "render/report_sections.h"
#include "render/rig_tables.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hocc::render::report {

void rig_coverage_section(const Manifest& m, Page& page) {
  if (m.rig_coverage.empty()) return;
  const fs::path file = m.rig_coverage / "coverage.json";
  const json c = read_json_file(file, m.path.string() + ": rig_coverage");
  const std::string where = file.string();
  Table figures = rig_coverage_table(c, where), overlaps = rig_overlaps_table(c, where);
  page.body << "<section id=\"rig\"><h2>Sensor coverage</h2>\n<p>What the rig sees on the robot's body";
  if (c.contains("world") && c["world"].is_string()) page.body << ", in " << html_escape(c["world"].get<std::string>());
  page.body << " (hocc rig-coverage, docs/RIG.md).</p>\n";
  page.add_table(figures);
  page.add_table(overlaps);
  // Images: each pose's floor map and the footprints of each rig, copied beside the page.
  for (const json& r : c["rigs"]) {
    const std::string rig = r["rig"].get<std::string>();
    if (!is_safe_name(rig))
      throw InputError(where + ": rig '" + rig + "' names image files: expected " + kSafeNameRule);
    std::vector<std::string> files;
    for (const json& p : r["poses"]) files.push_back(rig::floor_map_file(p["pose"].get<std::string>()));
    files.push_back(rig::kFootprintsFile);
    page.body << "<div class=\"frame\"><h3>" << html_escape(rig) << "</h3>\n";
    for (const std::string& f : files) {
      const fs::path src = m.rig_coverage / rig / f;
      if (!fs::exists(src)) throw InputError(where + ": " + src.string() + ": image missing");
      const std::string name = "rig_" + rig + "_" + f;
      write_file_atomically(page.out / "img" / name, read_file(src));
      ++page.images;
      page.body << figure("img/" + name, rig + ": " + f.substr(0, f.size() - 4));
    }
    page.body << "</div>\n";
  }
  page.body << "</section>\n";
}

}  // namespace hocc::render::report
