// The session fuzzer's structured inputs (session_zip_fuzz.cc): the four files of a saved
// take separated by NUL bytes → the stored zip web/train/session.js writes (CRC-32 per
// entry), so that a mutation of the manifest or the frames is read past the zip's checks.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace avhmm::fuzz {

inline std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

inline void put(std::string& out, std::uint32_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

// A stored zip of (name, bytes) entries.
inline std::string stored_zip(const std::vector<std::pair<std::string, std::string>>& files) {
  std::string out, directory;
  for (const auto& [name, bytes] : files) {
    const std::uint32_t offset = static_cast<std::uint32_t>(out.size()), crc = crc32(bytes);
    const auto size = static_cast<std::uint32_t>(bytes.size());
    put(out, 0x04034B50u, 4), put(out, 20, 2), put(out, 0, 2), put(out, 0, 2), put(out, 0, 4);
    put(out, crc, 4), put(out, size, 4), put(out, size, 4), put(out, static_cast<std::uint32_t>(name.size()), 2), put(out, 0, 2);
    out += name + bytes;
    put(directory, 0x02014B50u, 4), put(directory, 20, 2), put(directory, 20, 2), put(directory, 0, 2), put(directory, 0, 2);
    put(directory, 0, 4), put(directory, crc, 4), put(directory, size, 4), put(directory, size, 4);
    put(directory, static_cast<std::uint32_t>(name.size()), 2), put(directory, 0, 2), put(directory, 0, 2), put(directory, 0, 2);
    put(directory, 0, 2), put(directory, 0, 4), put(directory, offset, 4);
    directory += name;
  }
  const auto at = static_cast<std::uint32_t>(out.size());
  out += directory;
  put(out, 0x06054B50u, 4), put(out, 0, 2), put(out, 0, 2), put(out, static_cast<std::uint32_t>(files.size()), 2);
  put(out, static_cast<std::uint32_t>(files.size()), 2), put(out, static_cast<std::uint32_t>(directory.size()), 4), put(out, at, 4);
  put(out, 0, 2);
  return out;
}

// session.json \0 frames.csv \0 vertices.f32 (the rest, binary) → the zip (missing parts
// empty). No audio.wav: a structured input's manifest says "samples": 0 or is refused.
inline std::string pack_session(const std::string& input) {
  static const char* const kNames[] = {"session.json", "frames.csv", "vertices.f32"};
  std::vector<std::pair<std::string, std::string>> files;
  size_t at = 0;
  for (int i = 0; i < 3; ++i) {
    size_t end = i < 2 ? input.find('\0', at) : std::string::npos;
    if (end == std::string::npos) end = input.size();
    files.emplace_back(kNames[i], at < input.size() ? input.substr(at, end - at) : std::string());
    at = end + 1;
  }
  return stored_zip(files);
}

}  // namespace avhmm::fuzz
