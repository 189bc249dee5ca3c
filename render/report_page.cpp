#include "render/report_page.h"

#include "render/embedded_assets.h"
#include "render/panels.h"

namespace hocc::render::report {

void Page::add_table(Table t) {
  t.mark_best();
  body << t.html();
  tables.push_back(std::move(t));
}

void Page::add_chart(const Chart& c) {
  charts.push_back(c);
  body << "<figure class=\"chart-box\"><div class=\"chart\" id=\"chart-" << html_escape(c.id) << "\"></div>";
  if (!c.caption.empty()) body << "<figcaption>" << html_escape(c.caption) << "</figcaption>";
  body << "</figure>\n";
}

void Page::write_img(const std::string& name, const cv::Mat& img) {
  write_png(out / "img" / name, img);
  ++images;
}

std::string figure(const std::string& src, const std::string& caption) {
  return "<figure class=\"img\"><a href=\"" + html_escape(src) + "\"><img src=\"" + html_escape(src) + "\" alt=\"" +
         html_escape(caption) + "\" loading=\"eager\"></a><figcaption>" + html_escape(caption) +
         "</figcaption></figure>\n";
}

std::string page_html(const Manifest& m, const Page& page) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" << html_escape(m.title)
    << "</title>\n<style>\n"
    << embedded::report_css() << "</style>\n"
    << "<script src=\"assets/vega.min.js\"></script>\n"
       "<script src=\"assets/vega-lite.min.js\"></script>\n"
       "<script src=\"assets/vega-embed.min.js\"></script>\n"
       "</head><body>\n<h1>"
    << html_escape(m.title) << "</h1>\n";
  if (!m.description.empty()) o << "<p>" << html_escape(m.description) << "</p>\n";
  o << "<nav><a href=\"#summary\">Summary</a><a href=\"#benchmark\">Benchmark</a>"
    << (m.gate.empty() ? "" : "<a href=\"#gate\">Gate</a>") << "<a href=\"#charts\">Charts</a>"
    << (m.ablations.empty() ? "" : "<a href=\"#ablations\">Ablations</a>")
    << (m.findings.empty() ? "" : "<a href=\"#findings\">Findings</a>")
    << (m.dataset.empty() ? "" : "<a href=\"#dataset\">Dataset</a>")
    << (m.fidelity.empty() ? "" : "<a href=\"#fidelity\">Fidelity</a>")
    << (m.rig_coverage.empty() ? "" : "<a href=\"#rig\">Sensor coverage</a>")
    << (m.has_gallery || !m.dataset.empty() ? "<a href=\"#gallery\">Gallery</a>" : "")
    << "<a href=\"#provenance\">Provenance</a></nav>\n";
  o << page.body.str();
  for (const auto& c : page.charts) {
    std::string spec = c.spec.dump();
    // Keep "</script>" inside strings from closing the element ("<\/" is the same JSON string).
    for (size_t pos = 0; (pos = spec.find("</", pos)) != std::string::npos; pos += 3) spec.replace(pos, 2, "<\\/");
    o << "<script type=\"application/json\" class=\"vl-spec\" data-target=\"chart-" << html_escape(c.id) << "\">"
      << spec << "</script>\n";
  }
  o << "<script>\n" << embedded::report_js() << "</script>\n";
  if (page.viewer) o << "<script>\n" << embedded::viewer_js() << "</script>\n";
  o << "</body></html>\n";
  return o.str();
}

}  // namespace hocc::render::report
