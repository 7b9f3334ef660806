#pragma once
// The structure of a YAML, XML or JSON text, checked by parsers that never recurse before a
// recursive one (OpenCV's FileStorage, nlohmann::json) sees it: nesting depth and node count
// bounded for the grammar itself (block sequences "- - - …", XML with comments between its levels,
// JSON brackets), aliases and document types refused, duplicate YAML keys named. Syntax errors
// say the line and column (issue 28).

#include <cstddef>
#include <string>

#include "core/base/status.h"

namespace fringe::base {

struct StructureLimits {
  int max_depth = 64;            ///< collections (maps, sequences, elements) inside each other
  size_t max_nodes = 1u << 20;   ///< scalars and collections in all
};

/// kBadInput naming `path` (and the line and column) when `text` is not well-formed YAML, XML or
/// JSON, nests deeper than `limits.max_depth`, holds more than `limits.max_nodes` nodes, uses
/// YAML aliases or an XML document type, or repeats a key within one YAML mapping. The format
/// is told from the text: '<' first is XML, '{' or '[' JSON, anything else YAML (an OpenCV
/// "%YAML:1.0" first line is taken as its YAML directive).
Status CheckStructure(const std::string& path, const std::string& text, const StructureLimits& limits = {});

}  // namespace fringe::base
