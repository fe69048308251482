// The .fap text format: a small line-oriented parser that names the line of any error.
#include "avhmm/fap/fap_stream.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace avhmm {
namespace {

// Fields a present FAP occupies on a value line: FAP 1 (viseme) 4, FAP 2 (expression) 6.
int field_count(int id) { return id == 1 ? 4 : id == 2 ? 6 : 1; }

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> tokens;
  std::istringstream in(line);
  std::string token;
  while (in >> token) tokens.push_back(token);
  return tokens;
}

bool parse_int(const std::string& token, long* out) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(token.c_str(), &end, 10);
  if (errno != 0 || end == token.c_str() || *end != '\0' || v < -2147483647L || v > 2147483647L) return false;
  *out = v;
  return true;
}

Status range_error(const std::string& where, const FapInfo& fap, int v) {
  return Status::Error(where + "FAP " + std::to_string(fap.id) + " " + fap.name + " = " + std::to_string(v) +
                       " is outside the standard's range [" + std::to_string(fap.min_value) + ", " +
                       std::to_string(fap.max_value) + "]");
}

Status check_frame(const FapFrame& frame, const std::string& where) {
  for (int id = 1; id <= kNumFaps; ++id) {
    if (!frame.present[id - 1]) continue;
    const FapInfo* fap = find_fap(id);
    if (!fap) continue;  // other FAPs pass through unchecked
    const int v = frame.value[id - 1];
    if (v < fap->min_value || v > fap->max_value) return range_error(where, *fap, v);
  }
  return Status::Ok();
}

}  // namespace

Status validate_fap_stream(const FapStream& stream) {
  for (size_t i = 0; i < stream.frames.size(); ++i) {
    AVHMM_RETURN_IF_ERROR(check_frame(stream.frames[i], "fap: frame " + std::to_string(stream.frames[i].number) + ": "));
    if (i > 0 && stream.frames[i].number <= stream.frames[i - 1].number) {
      return Status::Error("fap: frame numbers must increase, got " + std::to_string(stream.frames[i - 1].number) +
                           " then " + std::to_string(stream.frames[i].number));
    }
  }
  return Status::Ok();
}

Result<FapStream> parse_fap_text(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  // The next line that is neither blank nor a comment, split into tokens.
  auto next = [&](std::vector<std::string>* tokens) {
    while (std::getline(in, line)) {
      ++line_number;
      const size_t first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      *tokens = split(line);
      return true;
    }
    return false;
  };
  auto where = [&]() { return source + ":" + std::to_string(line_number) + ": "; };

  std::vector<std::string> tokens;
  if (!next(&tokens)) return Status::Error(source + ": empty, expected the header \"2.1 NAME FRAMERATE NFRAMES\"");
  if (tokens.size() != 4 || tokens[0] != "2.1") {
    return Status::Error(where() + "expected the header \"2.1 NAME FRAMERATE NFRAMES\", got \"" + line + "\"");
  }
  FapStream stream;
  stream.name = tokens[1];
  char* end = nullptr;
  stream.frame_rate_hz = std::strtod(tokens[2].c_str(), &end);
  if (*end != '\0' || !(stream.frame_rate_hz > 0) || !std::isfinite(stream.frame_rate_hz)) {
    return Status::Error(where() + "frame rate \"" + tokens[2] + "\" is not a positive number");
  }
  long num_frames = 0;
  if (!parse_int(tokens[3], &num_frames) || num_frames < 0) {
    return Status::Error(where() + "frame count \"" + tokens[3] + "\" is not a non-negative integer");
  }

  while (next(&tokens)) {
    FapFrame frame;
    if (tokens.size() != kNumFaps) {
      return Status::Error(where() + "mask of frame " + std::to_string(stream.frames.size()) + " has " +
                           std::to_string(tokens.size()) + " flags, expected " + std::to_string(kNumFaps));
    }
    size_t fields = 1;
    for (int i = 0; i < kNumFaps; ++i) {
      if (tokens[i] != "0" && tokens[i] != "1") {
        return Status::Error(where() + "mask flag " + std::to_string(i + 1) + " is \"" + tokens[i] + "\", expected 0 or 1");
      }
      frame.present[i] = tokens[i] == "1";
      if (frame.present[i]) fields += field_count(i + 1);
    }
    const int mask_line = line_number;
    if (!next(&tokens)) {
      return Status::Error(source + ":" + std::to_string(mask_line) + ": mask without a value line");
    }
    if (tokens.size() != fields) {
      return Status::Error(where() + "value line has " + std::to_string(tokens.size()) + " numbers, the mask on line " +
                           std::to_string(mask_line) + " asks for " + std::to_string(fields) + " (frame number + values)");
    }
    std::vector<int> numbers;
    for (const std::string& token : tokens) {
      long v = 0;
      if (!parse_int(token, &v)) return Status::Error(where() + "\"" + token + "\" is not an integer");
      numbers.push_back(static_cast<int>(v));
    }
    frame.number = numbers[0];
    if (!stream.frames.empty() && frame.number <= stream.frames.back().number) {
      return Status::Error(where() + "frame number " + std::to_string(frame.number) + " does not follow " +
                           std::to_string(stream.frames.back().number));
    }
    size_t k = 1;
    for (int id = 1; id <= kNumFaps; ++id) {
      if (!frame.present[id - 1]) continue;
      if (id == 1) {
        for (int j = 0; j < 4; ++j) frame.viseme[j] = numbers[k++];
      } else if (id == 2) {
        for (int j = 0; j < 6; ++j) frame.expression[j] = numbers[k++];
      } else {
        frame.value[id - 1] = numbers[k++];
      }
    }
    AVHMM_RETURN_IF_ERROR(check_frame(frame, where()));
    stream.frames.push_back(frame);
  }
  if (static_cast<long>(stream.frames.size()) != num_frames) {
    return Status::Error(source + ": the header announces " + std::to_string(num_frames) + " frames, the file has " +
                         std::to_string(stream.frames.size()));
  }
  return stream;
}

Result<std::string> format_fap_text(const FapStream& stream) {
  if (stream.name.empty() || stream.name.find_first_of(" \t\r\n") != std::string::npos) {
    return Status::Error("fap: stream name \"" + stream.name + "\" must be one word");
  }
  if (!(stream.frame_rate_hz > 0) || !std::isfinite(stream.frame_rate_hz)) return Status::Error("fap: frame rate must be positive");
  AVHMM_RETURN_IF_ERROR(validate_fap_stream(stream));
  std::string out;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.10g", stream.frame_rate_hz);
  out += "2.1 " + stream.name + " " + buffer + " " + std::to_string(stream.frames.size()) + "\n";
  for (const FapFrame& frame : stream.frames) {
    for (int i = 0; i < kNumFaps; ++i) {
      out += frame.present[i] ? '1' : '0';
      out += i + 1 < kNumFaps ? ' ' : '\n';
    }
    out += std::to_string(frame.number);
    for (int id = 1; id <= kNumFaps; ++id) {
      if (!frame.present[id - 1]) continue;
      if (id == 1) {
        for (int v : frame.viseme) out += " " + std::to_string(v);
      } else if (id == 2) {
        for (int v : frame.expression) out += " " + std::to_string(v);
      } else {
        out += " " + std::to_string(frame.value[id - 1]);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace avhmm
