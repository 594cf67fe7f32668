// Reads a stream in blocks, counting what it consumed (the binary PLY
// pre-scan and reader: one istream::read per scalar was slow on large files).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <istream>
#include <vector>

namespace aobox {

class ByteReader {
 public:
  explicit ByteReader(std::istream& in) : in_(in), buffer_(size_t(1) << 16) {}
  // Copies the next n bytes to `out` (or skips them when out is null); false at the end of the file.
  bool read(char* out, uint64_t n) {
    while (n > 0) {
      if (pos_ == size_ && !fill()) return false;
      size_t k = size_t(std::min<uint64_t>(n, size_ - pos_));
      if (out) {
        std::memcpy(out, buffer_.data() + pos_, k);
        out += k;
      }
      pos_ += k;
      consumed_ += k;
      n -= k;
    }
    return true;
  }
  uint64_t consumed() const { return consumed_; }

 private:
  bool fill() {
    in_.read(buffer_.data(), std::streamsize(buffer_.size()));
    size_ = size_t(in_.gcount());
    pos_ = 0;
    return size_ > 0;
  }
  std::istream& in_;
  std::vector<char> buffer_;
  size_t pos_ = 0, size_ = 0;
  uint64_t consumed_ = 0;
};

}  // namespace aobox
