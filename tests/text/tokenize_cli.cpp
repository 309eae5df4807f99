// Helper for the differential parity test (test_text_py.py): reads one hex-encoded input per line from
// stdin, writes "<truncated 0|1>\t<hex token> <hex token>..." per line, using the C++ tokenizer with
// capacity kMaxTokens. Hex keeps any byte (NUL, newline, invalid UTF-8) intact on the pipe.
#include <cstdio>
#include <iostream>
#include <string>

#include "text/tokenizer.h"

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

int main() {
  std::string line;
  h2rat::Token tokens[h2rat::kMaxTokens];
  while (std::getline(std::cin, line)) {
    if (line.size() % 2 != 0) {
      std::fprintf(stderr, "tokenize_cli: odd-length hex line\n");
      return 2;
    }
    std::string input;
    for (std::size_t i = 0; i < line.size(); i += 2) {
      const int hi = hex_value(line[i]), lo = hex_value(line[i + 1]);
      if (hi < 0 || lo < 0) {
        std::fprintf(stderr, "tokenize_cli: bad hex digit\n");
        return 2;
      }
      input += static_cast<char>(hi * 16 + lo);
    }
    const auto r = h2rat::text::tokenize(input, tokens, h2rat::kMaxTokens);
    std::string out = r.truncated ? "1\t" : "0\t";
    for (int k = 0; k < r.count; ++k) {
      if (k) out += ' ';
      for (const char* p = tokens[k].text; *p; ++p) {
        char buf[3];
        std::snprintf(buf, sizeof(buf), "%02x", static_cast<unsigned char>(*p));
        out += buf;
      }
    }
    std::fputs(out.c_str(), stdout);
    std::fputc('\n', stdout);
  }
  return 0;
}
