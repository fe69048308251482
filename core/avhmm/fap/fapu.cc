// FAPU measurement (closed forms of Annex C) with the documented fallbacks of fapu.h.
#include "avhmm/fap/fapu.h"

#include <cmath>
#include <cstdio>

namespace avhmm {
namespace {

constexpr int kX = 0, kY = 1;

// Coordinate `axis` of feature point `fp`, or NaN when it is not mapped.
double coordinate(const std::vector<std::string>& names, const Eigen::Ref<const Eigen::MatrixXd>& positions,
                  const std::string& fp, int axis) {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == fp) return positions(static_cast<Eigen::Index>(i), axis);
  }
  return Fapu::kNaN;
}

std::string format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

// a − b when both are finite; checks that the distance is positive.
Status difference(double a, double b, const char* what, double* out, FapuSource* source) {
  if (!std::isfinite(a) || !std::isfinite(b)) return Status::Ok();  // stays missing
  const double d = a - b;
  if (!(d > 0)) {
    return Status::Error(std::string("fapu: ") + what + " = " + format(d) +
                         " on the neutral face is not positive (swapped feature points or a flipped axis?)");
  }
  *out = d;
  *source = FapuSource::kMeasured;
  return Status::Ok();
}

}  // namespace

double Fapu::unit(FapUnit which) const {
  switch (which) {
    case FapUnit::kMns: return mns0 / 1024.0;
    case FapUnit::kMw: return mw0 / 1024.0;
    case FapUnit::kEs: return es0 / 1024.0;
    case FapUnit::kEns: return ens0 / 1024.0;
    case FapUnit::kIrisd: return irisd0 / 1024.0;
    case FapUnit::kAu: return 1e-5;
  }
  return kNaN;
}

FapuSource Fapu::source(FapUnit which) const {
  switch (which) {
    case FapUnit::kMns: return mns0_source;
    case FapUnit::kMw: return mw0_source;
    case FapUnit::kEs: return es0_source;
    case FapUnit::kEns: return ens0_source;
    case FapUnit::kIrisd: return irisd0_source;
    case FapUnit::kAu: return FapuSource::kGiven;
  }
  return FapuSource::kMissing;
}

Result<Fapu> measure_fapu(const std::vector<std::string>& names, const Eigen::Ref<const Eigen::MatrixXd>& positions,
                          const FapuOptions& options) {
  if (positions.rows() != static_cast<Eigen::Index>(names.size()) || positions.cols() != 3) {
    return Status::Error("fapu: positions must be [" + std::to_string(names.size()) + ", 3], got [" +
                         std::to_string(positions.rows()) + ", " + std::to_string(positions.cols()) + "]");
  }
  auto at = [&](const char* fp, int axis) { return coordinate(names, positions, fp, axis); };
  Fapu fapu;
  AVHMM_RETURN_IF_ERROR(difference(at("3.1", kY), at("3.3", kY), "IRISD0 = 3.1.y − 3.3.y", &fapu.irisd0, &fapu.irisd0_source));
  AVHMM_RETURN_IF_ERROR(difference(at("3.5", kX), at("3.6", kX), "ES0 = 3.5.x − 3.6.x", &fapu.es0, &fapu.es0_source));
  AVHMM_RETURN_IF_ERROR(difference(at("3.5", kY), at("9.15", kY), "ENS0 = 3.5.y − 9.15.y", &fapu.ens0, &fapu.ens0_source));

  // MW0: given, measured, or mirrored from one corner about the lip midline.
  if (options.mw0 > 0) {
    fapu.mw0 = options.mw0;
    fapu.mw0_source = FapuSource::kGiven;
  } else {
    AVHMM_RETURN_IF_ERROR(difference(at("8.3", kX), at("8.4", kX), "MW0 = 8.3.x − 8.4.x", &fapu.mw0, &fapu.mw0_source));
    if (fapu.mw0_source == FapuSource::kMissing && options.mirror_single_corner) {
      const double corner = std::isfinite(at("8.3", kX)) ? at("8.3", kX) : at("8.4", kX);
      double midline = Fapu::kNaN;
      for (const char* fp : {"8.1", "8.2", "2.2", "2.3"}) {
        if (std::isfinite(at(fp, kX))) { midline = at(fp, kX); break; }
      }
      if (std::isfinite(corner) && std::isfinite(midline) && std::abs(corner - midline) > 0) {
        fapu.mw0 = 2 * std::abs(corner - midline);
        fapu.mw0_source = FapuSource::kMirroredCorner;
      }
    }
  }
  if (fapu.mw0_source == FapuSource::kMissing) {
    return Status::Error("fapu: MW0 cannot be measured: the mapping needs the outer lip corners 8.3 and 8.4 "
                         "(or one corner and a lip midline point 8.1/8.2/2.2/2.3), or a given mw0");
  }

  // MNS0: given, measured, or the anthropometric ratio to MW0.
  if (options.mns0 > 0) {
    fapu.mns0 = options.mns0;
    fapu.mns0_source = FapuSource::kGiven;
  } else {
    AVHMM_RETURN_IF_ERROR(difference(at("9.15", kY), at("2.2", kY), "MNS0 = 9.15.y − 2.2.y", &fapu.mns0, &fapu.mns0_source));
    if (fapu.mns0_source == FapuSource::kMissing) {
      if (!(options.mns0_per_mw0 > 0)) {
        return Status::Error("fapu: MNS0 cannot be measured (needs the nose base 9.15 and the inner upper lip 2.2) "
                             "and the MW0 fallback is off (mns0_per_mw0 <= 0)");
      }
      fapu.mns0 = options.mns0_per_mw0 * fapu.mw0;
      fapu.mns0_source = FapuSource::kMouthWidthRatio;
    }
  }
  return fapu;
}

const char* fapu_source_name(FapuSource source) {
  switch (source) {
    case FapuSource::kMissing: return "missing";
    case FapuSource::kMeasured: return "measured";
    case FapuSource::kGiven: return "given";
    case FapuSource::kMouthWidthRatio: return "mns0_per_mw0";
    case FapuSource::kMirroredCorner: return "mirrored_corner";
  }
  return "?";
}

}  // namespace avhmm
