// FAP values of one frame: a value per FAP id 1..68 and which of them are present — the
// content of one frame of a .fap stream, in FAPU (real-valued before quantisation).
#pragma once

#include <array>

#include "avhmm/fap/fap_table.h"

namespace avhmm {

struct FapValues {
  std::array<double, kNumFaps> value{};  // value[id − 1], in FAPU
  std::array<bool, kNumFaps> present{};  // present[id − 1]

  bool has(int id) const { return id >= 1 && id <= kNumFaps && present[id - 1]; }
  double get(int id) const { return has(id) ? value[id - 1] : 0.0; }
  void set(int id, double v) { value[id - 1] = v; present[id - 1] = true; }
  int count() const {
    int n = 0;
    for (bool p : present) n += p;
    return n;
  }
};

}  // namespace avhmm
