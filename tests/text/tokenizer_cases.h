// Reader for tests/text/tokenizer_cases.tsv, the test vectors shared with the Python tokenizer test.
#pragma once

#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace h2rat::test {

struct TokenizerCase {
  int line = 0;
  int capacity = 0;
  std::string input;
  std::vector<std::string> tokens;
  bool truncated = false;
};

// Undoes the file's escapes: \\, \t, \n, \r, \xNN.
inline std::string unescape(const std::string& field, int line) {
  std::string out;
  for (std::size_t i = 0; i < field.size(); ++i) {
    if (field[i] != '\\') {
      out += field[i];
      continue;
    }
    if (i + 1 >= field.size()) throw std::runtime_error("dangling backslash on line " + std::to_string(line));
    const char e = field[++i];
    if (e == '\\') out += '\\';
    else if (e == 't') out += '\t';
    else if (e == 'n') out += '\n';
    else if (e == 'r') out += '\r';
    else if (e == 'x' && i + 2 < field.size()) {
      out += static_cast<char>(std::stoi(field.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      throw std::runtime_error("bad escape on line " + std::to_string(line));
    }
  }
  return out;
}

inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = s.find(sep, start);
    parts.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

inline std::vector<TokenizerCase> load_tokenizer_cases(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::vector<TokenizerCase> cases;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (text.empty() || text[0] == '#') continue;
    const std::vector<std::string> fields = split(text, '\t');
    if (fields.size() != 4) throw std::runtime_error("line " + std::to_string(line) + ": expected 4 fields");
    TokenizerCase c;
    c.line = line;
    c.capacity = std::stoi(fields[0]);
    c.input = unescape(fields[1], line);
    if (!fields[2].empty()) {
      for (const std::string& t : split(fields[2], ' ')) c.tokens.push_back(unescape(t, line));
    }
    c.truncated = fields[3] == "1";
    cases.push_back(std::move(c));
  }
  return cases;
}

}  // namespace h2rat::test
