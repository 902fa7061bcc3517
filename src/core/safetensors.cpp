#include "rl2/safetensors.h"

#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace rl2 {
namespace {

// A small JSON reader: enough for a safetensors header (objects, arrays, strings,
// integers; true/false/null skipped over), nothing more.
struct Json {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = kNull;
  double number = 0;
  std::string text;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& s) : s_(s) {}

  Json document() {
    Json j = value(0);
    skipSpace();
    if (i_ != s_.size()) fail("trailing characters");
    return j;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(what + " at byte " + std::to_string(i_) + " of the header");
  }
  void skipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  char peek() {
    skipSpace();
    if (i_ >= s_.size()) fail("unexpected end");
    return s_[i_];
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  Json value(int depth) {
    if (depth > 16) fail("nesting too deep");
    const char c = peek();
    Json j;
    if (c == '{') {
      j.kind = Json::kObject;
      ++i_;
      if (peek() == '}') {
        ++i_;
        return j;
      }
      for (;;) {
        if (peek() != '"') fail("expected a member name");
        std::string name = string();
        expect(':');
        j.members.emplace_back(std::move(name), value(depth + 1));
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect('}');
        return j;
      }
    }
    if (c == '[') {
      j.kind = Json::kArray;
      ++i_;
      if (peek() == ']') {
        ++i_;
        return j;
      }
      for (;;) {
        j.items.push_back(value(depth + 1));
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect(']');
        return j;
      }
    }
    if (c == '"') {
      j.kind = Json::kString;
      j.text = string();
      return j;
    }
    if (c == '-' || std::isdigit(static_cast<unsigned char>(c))) {
      j.kind = Json::kNumber;
      size_t used = 0;
      try {
        j.number = std::stod(s_.substr(i_, 32), &used);
      } catch (const std::exception&) {
        fail("bad number");
      }
      i_ += used;
      return j;
    }
    for (const char* word : {"true", "false", "null"}) {
      if (s_.compare(i_, std::strlen(word), word) == 0) {
        i_ += std::strlen(word);
        j.kind = word[0] == 'n' ? Json::kNull : Json::kBool;
        return j;
      }
    }
    fail("unexpected character");
  }
  std::string string() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\') {
        if (i_ >= s_.size()) fail("unterminated escape");
        const char e = s_[i_++];
        switch (e) {
          case '"': case '\\': case '/': out += e; break;
          case 'b': out += '\b'; break;
          case 'f': out += '\f'; break;
          case 'n': out += '\n'; break;
          case 'r': out += '\r'; break;
          case 't': out += '\t'; break;
          case 'u': {
            if (i_ + 4 > s_.size()) fail("short \\u escape");
            const unsigned long code = std::stoul(s_.substr(i_, 4), nullptr, 16);
            i_ += 4;
            if (code > 0x7f) fail("non-ASCII \\u escape");
            out += static_cast<char>(code);
            break;
          }
          default: fail("bad escape");
        }
      } else {
        out += c;
      }
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }

  const std::string& s_;
  size_t i_ = 0;
};

const Json* member(const Json& o, const std::string& name) {
  for (const auto& m : o.members)
    if (m.first == name) return &m.second;
  return nullptr;
}

}  // namespace

SafetensorsFile parseSafetensors(const std::string& bytes, const std::string& what) {
  auto fail = [&](const std::string& why) -> std::runtime_error {
    return std::runtime_error("weights file '" + what + "' is not a usable safetensors file: " + why);
  };
  if (bytes.size() < 8) throw fail("shorter than its 8-byte header length");
  uint64_t n = 0;
  for (int b = 7; b >= 0; --b) n = (n << 8) | static_cast<unsigned char>(bytes[b]);
  if (n > bytes.size() - 8 || n > (100u << 20)) throw fail("header length " + std::to_string(n) + " exceeds the file");
  Json header;
  try {
    header = JsonParser(bytes.substr(8, n)).document();
  } catch (const std::invalid_argument& e) {
    throw fail(std::string("bad JSON header (") + e.what() + ")");
  }
  if (header.kind != Json::kObject) throw fail("the header is not a JSON object");
  const size_t data_begin = 8 + n;
  const size_t data_size = bytes.size() - data_begin;
  SafetensorsFile out;
  for (const auto& [name, t] : header.members) {
    if (name == "__metadata__") {
      if (t.kind != Json::kObject) throw fail("__metadata__ is not an object");
      for (const auto& [k, v] : t.members) {
        if (v.kind != Json::kString) throw fail("__metadata__ entry '" + k + "' is not a string");
        out.metadata[k] = v.text;
      }
      continue;
    }
    const Json* dtype = member(t, "dtype");
    const Json* shape = member(t, "shape");
    const Json* offsets = member(t, "data_offsets");
    if (t.kind != Json::kObject || !dtype || !shape || !offsets || dtype->kind != Json::kString ||
        shape->kind != Json::kArray || offsets->kind != Json::kArray || offsets->items.size() != 2) {
      throw fail("tensor '" + name + "' needs dtype, shape and data_offsets");
    }
    if (dtype->text != "F32") throw fail("tensor '" + name + "' is " + dtype->text + " (rl2 reads F32 only)");
    WeightTensor w;
    size_t count = 1;
    for (const Json& d : shape->items) {
      if (d.kind != Json::kNumber || d.number < 0 || d.number > 1e9 || d.number != static_cast<double>(static_cast<int>(d.number))) {
        throw fail("tensor '" + name + "' has a bad shape");
      }
      w.shape.push_back(static_cast<int>(d.number));
      count *= static_cast<size_t>(d.number);
    }
    const double b = offsets->items[0].number, e = offsets->items[1].number;
    if (offsets->items[0].kind != Json::kNumber || offsets->items[1].kind != Json::kNumber || b < 0 || e < b ||
        e > static_cast<double>(data_size) || e - b != static_cast<double>(count * sizeof(float))) {
      throw fail("tensor '" + name + "' has data_offsets that do not fit its shape or the file");
    }
    w.values.resize(count);
    if (count) std::memcpy(w.values.data(), bytes.data() + data_begin + static_cast<size_t>(b), count * sizeof(float));
    out.tensors.emplace(name, std::move(w));
  }
  return out;
}

SafetensorsFile readSafetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("weights file '" + path + "' cannot be opened (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseSafetensors(ss.str(), path);
}

}  // namespace rl2
