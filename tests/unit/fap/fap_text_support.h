// Test helpers for .fap text: the mask line of a frame, as Xface and avhmm write it.
#pragma once

#include <initializer_list>
#include <string>

namespace avhmm::test {

// A mask line with the flags of `ids` set (68 flags unless `length` says otherwise).
inline std::string fap_mask(std::initializer_list<int> ids, int length = 68) {
  std::string m;
  for (int i = 1; i <= length; ++i) {
    bool on = false;
    for (int id : ids) on = on || id == i;
    m += on ? "1" : "0";
    m += i < length ? " " : "\n";
  }
  return m;
}

}  // namespace avhmm::test
