// A small exact binary codec for shard files (issue 7): unsigned LEB128
// varints, doubles as their raw IEEE-754 bits (8 bytes, little endian), and
// length-prefixed strings. Decoding reads from the front of a string_view and
// returns false on truncated or malformed input.
#ifndef BISAC_MONTECARLO_BYTE_CODEC_H_
#define BISAC_MONTECARLO_BYTE_CODEC_H_

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace bisac::codec {

inline void PutVarint(std::string* out, std::uint64_t v) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}

inline bool GetVarint(std::string_view* in, std::uint64_t* v) {
  std::uint64_t r = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (in->empty()) return false;
    const auto b = static_cast<unsigned char>(in->front());
    in->remove_prefix(1);
    r |= static_cast<std::uint64_t>(b & 0x7f) << shift;
    if ((b & 0x80) == 0) {
      *v = r;
      return true;
    }
  }
  return false;
}

inline void PutU64(std::string* out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

inline bool GetU64(std::string_view* in, std::uint64_t* v) {
  if (in->size() < 8) return false;
  std::uint64_t r = 0;
  for (int i = 0; i < 8; ++i) {
    r |= static_cast<std::uint64_t>(static_cast<unsigned char>((*in)[i])) << (8 * i);
  }
  in->remove_prefix(8);
  *v = r;
  return true;
}

// The exact bits: NaN payloads, signed zeros and infinities survive.
inline void PutDouble(std::string* out, double x) { PutU64(out, std::bit_cast<std::uint64_t>(x)); }

inline bool GetDouble(std::string_view* in, double* x) {
  std::uint64_t bits = 0;
  if (!GetU64(in, &bits)) return false;
  *x = std::bit_cast<double>(bits);
  return true;
}

inline void PutString(std::string* out, std::string_view s) {
  PutVarint(out, s.size());
  out->append(s);
}

inline bool GetString(std::string_view* in, std::string* s) {
  std::uint64_t n = 0;
  if (!GetVarint(in, &n) || n > in->size()) return false;
  s->assign(in->data(), static_cast<std::size_t>(n));
  in->remove_prefix(static_cast<std::size_t>(n));
  return true;
}

inline bool GetInt(std::string_view* in, int* v) {
  std::uint64_t u = 0;
  if (!GetVarint(in, &u) || u > 0x7fffffffu) return false;
  *v = static_cast<int>(u);
  return true;
}

// FNV-1a, 64 bits: detects accidental mismatches (not a cryptographic hash).
inline std::uint64_t Fnv1a64(std::string_view s, std::uint64_t h = 0xcbf29ce484222325ull) {
  for (const char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace bisac::codec

#endif  // BISAC_MONTECARLO_BYTE_CODEC_H_
