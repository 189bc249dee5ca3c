// The report's input: the experiment manifest (docs/REPORT.md, "hocc-report-manifest/1") and the
// `hocc eval` result of each run it lists (docs/METRICS.md).
//
// read_manifest reads and checks everything up front (every result is parsed, every named file must
// exist) so that bad input fails before the report folder is started. Internal to render/report*.cpp.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hocc::render::report {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One run of the manifest's `runs` list and its result.
struct Run {
  std::string name, method, modality;
  std::string where;       ///< "<manifest>: runs[i] (<name>)", the prefix of errors about this run
  double frames = kNaN;    ///< temporal input frames; NaN when not given
  double params_m = kNaN;  ///< parameters, millions; NaN when not given
  bool in_main = true;     ///< a row of the main table (else only in its ablations)
  nlohmann::json settings = nlohmann::json::object();  ///< free-form, shown verbatim
  nlohmann::json timings = nlohmann::json::object();   ///< stage -> wall-clock seconds
  /// The parsed `hocc eval` RESULT.json; with several seeds, their mean (every metric averaged
  /// over the seeds, ci95 dropped: the seed spread replaces it).
  nlohmann::json result;
  /// `seed_results` of the manifest: one result per training seed (empty: one seed), and its seeds.
  std::vector<nlohmann::json> seed_results;
  std::vector<int> seeds;
  std::vector<std::filesystem::path> seed_paths;
  /// Absolute or manifest-relative files; empty when the manifest names none.
  std::filesystem::path result_path, config_path, loss_log, val_log, predictions;
  std::string seed;
  std::string init_from;   ///< the experiment's `pretrain:` entry its training started from; empty: none
  bool reference = false;  ///< a non-learned reference predictor (prior, lidar_sweep)
};

struct Ablation {
  std::string name, title;
  std::string variable;           ///< frames, params_m, modality, method or settings.<key>
  std::vector<std::string> runs;  ///< run names, in table order
};

/// A claim of the paper the report checks: run `better` scores above run `worse` on each metric.
struct Finding {
  std::string claim, better, worse;
  std::vector<std::string> metrics;  ///< mIoU, RayIoU, geometric_IoU, RayPQ
  std::string report;                ///< the paper's numbers, as text
};

/// A gallery frame: either a dataset frame (clip, frame) or a bare ground-truth file (and prediction).
struct GalleryItem {
  std::string title;
  std::string clip, frame;         ///< dataset frame
  std::filesystem::path gt, pred;  ///< bare labels.npz files
};

struct Manifest {
  std::filesystem::path path;  ///< the manifest file
  std::filesystem::path dir;   ///< its folder: relative paths are resolved against it
  std::string title = "hocc report", description;
  std::string classes = "home";  ///< class set name or YAML file, for bare gallery files
  std::vector<Run> runs;
  std::vector<Ablation> ablations;
  std::vector<Finding> findings;
  std::filesystem::path dataset;  ///< empty: no dataset section
  std::string split = "all";
  int dataset_max_frames = 200;        ///< labelled frames counted for the class frequencies
  std::filesystem::path fidelity;      ///< annotation fidelity JSON, empty when none
  std::filesystem::path gate;          ///< `hocc gate --out` JSON (hocc-gate/1), empty when none
  std::filesystem::path rig_coverage;  ///< a `hocc rig-coverage` output folder, empty when none
  std::string gallery_run;             ///< run whose predictions the gallery shows; empty: ground truth only
  std::string gallery_view = "chase";
  int gallery_max = 3;  ///< frames picked from the split when the gallery lists none
  bool gallery_animate = true;
  std::vector<GalleryItem> gallery;
  bool has_gallery = false;
  nlohmann::json provenance = nlohmann::json::object();

  /// The rows of the main table: the runs with `main` true, or every run when none has.
  std::vector<const Run*> main_runs() const;
  /// `p` resolved against the manifest's folder unless absolute.
  std::filesystem::path resolve(const std::string& p) const;
};

/// Reads and checks the manifest and every result it lists. Throws InputError naming the manifest,
/// the run (index and name), the file and the field.
Manifest read_manifest(const std::filesystem::path& path);

}  // namespace hocc::render::report
