// can_codec.hpp - the protocol codec for the host, in physical units (double).
//
// The frame layouts are the firmware's, generated from firmware/protocol/wallbrace.dbc
// (wb_can_gen.h); this adds the double <-> raw conversion the host needs: encoding rounds to
// nearest and saturates to the signal's DBC range (it never wraps), and refuses NaN with an
// error naming the frame and the signal, so a NaN never reaches the bus.
#pragma once

#include <array>
#include <cstdint>
#include <string>

extern "C" {
#include "wb_can_gen.h"
#include "wb_codec.h"
}

namespace wb {

// A decoded frame: physical values in signal order (the DBC's), and the raw integers.
struct Decoded {
  wb_reject status = WB_REJ_UNKNOWN;
  std::array<double, WB_MAX_SIGS> value{};
  std::array<int32_t, WB_MAX_SIGS> raw{};
};

// Physical value -> raw integer of one signal: round, saturate; throws std::invalid_argument for
// NaN, naming `what` (e.g. "SETPOINT.SP_Q_D").
int32_t to_raw(const wb_sig_desc& d, double x, const std::string& what);
double from_raw(const wb_sig_desc& d, int32_t raw);

// Encodes physical values (one per signal, the CRC slot ignored) into a frame with the ID.
wb_can_frame encode(const wb_frame_type& type, unsigned index,
                    const std::array<double, WB_MAX_SIGS>& values);
// Decodes a frame of a known type (checks DLC, ranges, CRC).
Decoded decode(const wb_frame_type& type, const wb_can_frame& f);

// The frame type an ID belongs to (nullptr if none) and its node/group index.
const wb_frame_type* frame_type_of(uint32_t id, unsigned* index);
const wb_frame_type& frame_type(const char* name);  // throws std::out_of_range

}  // namespace wb
