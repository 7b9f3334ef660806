#include "core/base/structure_check.h"

#include <expat.h>
#include <yaml.h>

#include <algorithm>
#include <cctype>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

namespace fringe::base {
namespace {

std::string At(size_t line, size_t column) {
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// The line and column (from 1) of byte `pos` of `text`.
std::string AtByte(const std::string& text, size_t pos) {
  pos = std::min(pos, text.size());
  size_t line = 1, column = 1;
  for (size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') ++line, column = 1;
    else ++column;
  }
  return At(line, column);
}

// ----- YAML: libyaml's event parser (a state machine, no recursion) -----------------------------
Status CheckYaml(const std::string& path, std::string text, const StructureLimits& limits) {
  // OpenCV writes "%YAML:1.0" (not YAML's "%YAML 1.1"): read it as the comment it is to us.
  if (text.rfind("%YAML:", 0) == 0) text[0] = '#';
  yaml_parser_t parser;
  if (!yaml_parser_initialize(&parser)) return Status::IoError(path + ": cannot start the YAML parser");
  yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());
  struct Level {
    bool mapping = false, expect_key = true;
    std::set<std::string> keys;
  };
  std::vector<Level> levels;
  size_t nodes = 0;
  Status result;
  // A node begins inside the innermost collection: a scalar key of a mapping must not repeat.
  auto begin_node = [&](const yaml_event_t& e, const char* scalar) -> Status {
    if (++nodes > limits.max_nodes)
      return Status::BadInput(path + ": more than " + std::to_string(limits.max_nodes) + " values (" +
                              At(e.start_mark.line + 1, e.start_mark.column + 1) + ")");
    if (levels.empty() || !levels.back().mapping) return Status::Ok();
    Level& l = levels.back();
    if (l.expect_key && scalar && !l.keys.insert(scalar).second)
      return Status::BadInput(path + ": " + At(e.start_mark.line + 1, e.start_mark.column + 1) + ": the key '" + scalar +
                              "' appears twice in one mapping");
    l.expect_key = !l.expect_key;
    return Status::Ok();
  };
  for (bool done = false; !done && result.ok();) {
    yaml_event_t e;
    if (!yaml_parser_parse(&parser, &e)) {
      const std::string problem = parser.problem ? parser.problem : "malformed YAML";
      const std::string context = parser.context ? std::string(" ") + parser.context : "";
      result = Status::BadInput(path + ": " + At(parser.problem_mark.line + 1, parser.problem_mark.column + 1) + ": " +
                                problem + context);
      break;
    }
    switch (e.type) {
      case YAML_STREAM_END_EVENT: done = true; break;
      case YAML_ALIAS_EVENT:
        result = Status::BadInput(path + ": " + At(e.start_mark.line + 1, e.start_mark.column + 1) +
                                  ": YAML aliases (*name) are not accepted");
        break;
      case YAML_SCALAR_EVENT:
        result = begin_node(e, reinterpret_cast<const char*>(e.data.scalar.value));
        break;
      case YAML_SEQUENCE_START_EVENT:
      case YAML_MAPPING_START_EVENT:
        result = begin_node(e, nullptr);
        if (result.ok() && static_cast<int>(levels.size()) >= limits.max_depth)
          result = Status::BadInput(path + ": " + At(e.start_mark.line + 1, e.start_mark.column + 1) + ": nests deeper than " +
                                    std::to_string(limits.max_depth) + " levels");
        levels.push_back({e.type == YAML_MAPPING_START_EVENT, true, {}});
        break;
      case YAML_SEQUENCE_END_EVENT:
      case YAML_MAPPING_END_EVENT:
        if (!levels.empty()) levels.pop_back();
        break;
      case YAML_DOCUMENT_START_EVENT:
        levels.clear();
        break;
      default: break;
    }
    yaml_event_delete(&e);
  }
  yaml_parser_delete(&parser);
  return result;
}

// ----- XML: expat (a stream parser with handlers, no recursion) ---------------------------------
struct XmlState {
  XML_Parser parser = nullptr;
  int depth = 0;
  size_t nodes = 0;
  StructureLimits limits;
  std::string error;
};

void XMLCALL XmlStart(void* data, const XML_Char*, const XML_Char**) {
  auto* s = static_cast<XmlState*>(data);
  if (++s->depth > s->limits.max_depth) s->error = "nests deeper than " + std::to_string(s->limits.max_depth) + " levels";
  else if (++s->nodes > s->limits.max_nodes) s->error = "more than " + std::to_string(s->limits.max_nodes) + " elements";
  if (!s->error.empty()) XML_StopParser(s->parser, XML_FALSE);
}
void XMLCALL XmlEnd(void* data, const XML_Char*) { --static_cast<XmlState*>(data)->depth; }
void XMLCALL XmlDoctype(void* data, const XML_Char*, const XML_Char*, const XML_Char*, int) {
  auto* s = static_cast<XmlState*>(data);
  s->error = "a document type (<!DOCTYPE …>) is not accepted";
  XML_StopParser(s->parser, XML_FALSE);
}

Status CheckXml(const std::string& path, const std::string& text, const StructureLimits& limits) {
  XmlState s;
  s.limits = limits;
  s.parser = XML_ParserCreate(nullptr);
  if (!s.parser) return Status::IoError(path + ": cannot start the XML parser");
  XML_SetUserData(s.parser, &s);
  XML_SetElementHandler(s.parser, XmlStart, XmlEnd);
  XML_SetStartDoctypeDeclHandler(s.parser, XmlDoctype);
  const bool ok = text.size() <= static_cast<size_t>(std::numeric_limits<int>::max()) &&
                  XML_Parse(s.parser, text.data(), static_cast<int>(text.size()), XML_TRUE) == XML_STATUS_OK;
  Status result;
  if (!ok) {
    const std::string where = At(XML_GetCurrentLineNumber(s.parser), XML_GetCurrentColumnNumber(s.parser) + 1);
    const std::string what = !s.error.empty() ? s.error : XML_ErrorString(XML_GetErrorCode(s.parser));
    result = Status::BadInput(path + ": " + where + ": " + what);
  }
  XML_ParserFree(s.parser);
  return result;
}

// ----- JSON: nlohmann's SAX interface (its parser keeps an explicit stack) -----------------------
class JsonChecker : public nlohmann::json_sax<nlohmann::json> {
 public:
  JsonChecker(const std::string& text, const StructureLimits& limits) : text_(text), limits_(limits) {}
  bool null() override { return Node(); }
  bool boolean(bool) override { return Node(); }
  bool number_integer(number_integer_t) override { return Node(); }
  bool number_unsigned(number_unsigned_t) override { return Node(); }
  bool number_float(number_float_t, const string_t&) override { return Node(); }
  bool string(string_t&) override { return Node(); }
  bool binary(binary_t&) override { return Node(); }
  bool start_object(std::size_t) override { return Open(true); }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t) override { return Open(false); }
  bool end_array() override { return Close(); }
  bool key(string_t& k) override {
    if (!keys_.back().insert(k).second) return Fail("the key \"" + k + "\" appears twice in one object");
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) override {
    // "[json.exception.parse_error.101] parse error at line 3, column 7: syntax error …": the
    // library's own words after its prefix.
    std::string what = e.what();
    const size_t colon = what.find(": ", what.find("parse error"));
    error_ = AtByte(text_, position > 0 ? position - 1 : 0) + ": not valid JSON: " +
             (colon == std::string::npos ? what : what.substr(colon + 2));
    return false;
  }
  const std::string& error() const { return error_; }

 private:
  bool Node() {
    if (++nodes_ > limits_.max_nodes) return Fail("more than " + std::to_string(limits_.max_nodes) + " values");
    return true;
  }
  bool Open(bool object) {
    if (!Node()) return false;
    if (++depth_ > limits_.max_depth) return Fail("nests deeper than " + std::to_string(limits_.max_depth) + " levels");
    keys_.emplace_back();
    (void)object;
    return true;
  }
  bool Close() {
    --depth_;
    if (!keys_.empty()) keys_.pop_back();
    return true;
  }
  bool Fail(const std::string& why) {
    error_ = why;
    return false;
  }
  const std::string& text_;
  StructureLimits limits_;
  int depth_ = 0;
  size_t nodes_ = 0;
  std::vector<std::set<std::string>> keys_;
  std::string error_;
};

Status CheckJson(const std::string& path, const std::string& text, const StructureLimits& limits) {
  JsonChecker checker(text, limits);
  const bool ok = nlohmann::json::sax_parse(text, &checker);
  if (ok) return Status::Ok();
  return Status::BadInput(path + ": " + (checker.error().empty() ? std::string("malformed JSON") : checker.error()));
}

}  // namespace

Status CheckStructure(const std::string& path, const std::string& text, const StructureLimits& limits) {
  size_t i = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;  // a UTF-8 byte-order mark
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  if (i < text.size() && text[i] == '<') return CheckXml(path, text, limits);
  if (i < text.size() && (text[i] == '{' || text[i] == '[')) return CheckJson(path, text, limits);
  return CheckYaml(path, text, limits);
}

}  // namespace fringe::base
