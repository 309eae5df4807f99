#include "npy.h"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace h2rat_infer {

h2rat::Status write_npy_float32(const std::string& path, const std::vector<int>& shape, const float* data) {
  const std::uint16_t probe = 1;
  if (*reinterpret_cast<const std::uint8_t*>(&probe) != 1) {
    return h2rat::Status::Error(h2rat::StatusCode::unsupported, "npy: big-endian hosts are not supported");
  }
  std::size_t count = 1;
  std::string dims;  // "14, 14, 512"; a 1-d shape is written "(n,)" as Python's tuple syntax needs
  for (std::size_t i = 0; i < shape.size(); ++i) {
    count *= static_cast<std::size_t>(shape[i]);
    dims += (i ? ", " : "") + std::to_string(shape[i]);
  }
  if (shape.size() == 1) dims += ",";
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
  // magic(6) + version(2) + header length(2) + header, padded with spaces to a multiple of 64, ending in \n.
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    return h2rat::Status::Error(h2rat::StatusCode::io_error, "cannot write %s: %s", path.c_str(),
                                std::strerror(errno));
  }
  const unsigned char preamble[10] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0,
                                      static_cast<unsigned char>(header.size() & 0xff),
                                      static_cast<unsigned char>(header.size() >> 8)};
  bool ok = std::fwrite(preamble, 1, sizeof(preamble), f) == sizeof(preamble);
  ok = ok && std::fwrite(header.data(), 1, header.size(), f) == header.size();
  ok = ok && std::fwrite(data, sizeof(float), count, f) == count;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) return h2rat::Status::Error(h2rat::StatusCode::io_error, "error writing %s", path.c_str());
  return h2rat::Status::Ok();
}

}  // namespace h2rat_infer
