#include "can_codec.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace wb {

namespace {
double scale_of(const wb_sig_desc& d) {
  return d.exp2 == WB_EXP2_RAW ? 1.0 : std::ldexp(1.0, d.exp2);
}
}  // namespace

int32_t to_raw(const wb_sig_desc& d, double x, const std::string& what) {
  if (std::isnan(x)) {
    throw std::invalid_argument(what + ": NaN cannot be encoded");
  }
  double r = std::nearbyint(x / scale_of(d));
  // saturate in double first: a huge value must not overflow the integer conversion
  r = std::fmax(static_cast<double>(d.raw_min), std::fmin(static_cast<double>(d.raw_max), r));
  return static_cast<int32_t>(r);
}

double from_raw(const wb_sig_desc& d, int32_t raw) { return raw * scale_of(d); }

wb_can_frame encode(const wb_frame_type& type, unsigned index,
                    const std::array<double, WB_MAX_SIGS>& values) {
  if (index < type.index_min || index > type.index_max) {
    throw std::invalid_argument(std::string(type.name) + ": index " + std::to_string(index) +
                                " outside " + std::to_string(type.index_min) + ".." +
                                std::to_string(type.index_max));
  }
  const wb_frame_desc& fd = *type.desc;
  int32_t raw[WB_MAX_SIGS] = {};
  for (unsigned i = 0; i < fd.nsig; ++i) {
    if (static_cast<int>(i) != fd.crc_sig) {
      raw[i] = to_raw(fd.sigs[i], values[i], std::string(type.name) + "." + type.sig_names[i]);
    }
  }
  wb_can_frame f;
  wb_encode(&fd, type.id_base + index, raw, &f);
  return f;
}

Decoded decode(const wb_frame_type& type, const wb_can_frame& f) {
  Decoded d;
  int32_t raw[WB_MAX_SIGS] = {};
  d.status = wb_decode(type.desc, &f, raw);
  if (d.status == WB_OK) {
    for (unsigned i = 0; i < type.desc->nsig; ++i) {
      d.raw[i] = raw[i];
      d.value[i] = from_raw(type.desc->sigs[i], raw[i]);
    }
  }
  return d;
}

const wb_frame_type* frame_type_of(uint32_t id, unsigned* index) {
  for (unsigned t = 0; t < WB_FRAME_TYPE_COUNT; ++t) {
    const wb_frame_type& ft = wb_frame_types[t];
    if (id >= ft.id_base + ft.index_min && id <= ft.id_base + ft.index_max) {
      if (index) *index = id - ft.id_base;
      return &ft;
    }
  }
  return nullptr;
}

const wb_frame_type& frame_type(const char* name) {
  for (unsigned t = 0; t < WB_FRAME_TYPE_COUNT; ++t) {
    if (std::strcmp(wb_frame_types[t].name, name) == 0) return wb_frame_types[t];
  }
  throw std::out_of_range(std::string("no frame type ") + name);
}

}  // namespace wb
