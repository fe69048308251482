// The training date a model records (provenance.date): the clock's, unless
// SOURCE_DATE_EPOCH (the reproducible-builds convention) fixes it, so that a rebuilt model
// can be byte-identical. The core takes the date from its caller: it has no clock.
#pragma once

#include <string>

namespace avhmm::io {

// "YYYY-MM-DDTHH:MM:SSZ" (UTC).
std::string model_date_utc();

}  // namespace avhmm::io
