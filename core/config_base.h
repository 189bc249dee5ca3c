// Config composition: the `base:` key (docs/EXPERIMENTS.md, "Composing configs").
//
// A config document may name, in a top-level `base:` key, another config file whose keys it
// overrides, like mmdetection3d's `_base_`. The path is relative to the folder of the file that
// names it. Maps merge key by key (the base's keys keep their order, new keys follow); scalars,
// lists and nulls replace. A base may have a base of its own; a cycle is an InputError.
// ConfigNode::load_file and ConfigNode::parse resolve `base:` before any key is read, so every
// config reader of hocc (data, model, experiment, gate, metric) accepts it.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

namespace hocc {

/// `over` laid over `base`: maps merge key by key, everything else in `over` replaces. Neither
/// argument is modified; the result shares no node with them.
YAML::Node merge_config(const YAML::Node& base, const YAML::Node& over);

/// `doc` (read from `file`, or named `file` in errors) with its `base:` chain merged in and the
/// `base` key removed. A document without `base:` is returned as it is. `chain`, if given,
/// receives the base files in the order they were read (nearest first). Errors (a missing or
/// invalid base file, a cycle, a `base` that is not a file name) are InputErrors naming `file`,
/// the base and, for errors inside a base, "(via base X)".
YAML::Node resolve_base(const YAML::Node& doc, const std::filesystem::path& file,
                        std::vector<std::string>* chain = nullptr);

/// The text of the config at `path` as its readers see it: the file's bytes when it has no
/// `base:` key (so cache keys of such files never change), otherwise the merged document after a
/// one-line comment naming the files merged (relative to `path`'s folder, so that the text does
/// not depend on where the files are). An unreadable file is an InputError.
std::string resolve_config_text(const std::filesystem::path& path);

namespace detail {
/// "WHERE: invalid YAML at line N: what": the one message of a YAML syntax error.
std::string yaml_error(const std::string& where, const YAML::Exception& e);
}  // namespace detail

}  // namespace hocc
