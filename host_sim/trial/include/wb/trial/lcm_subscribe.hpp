// lcm_subscribe.hpp - subscribe a member function to decoded messages of one channel.
//
// Through LCM's C API on purpose: the C++ wrapper's member-handler subscription
// (lcm-cpp-impl.hpp, LCMMHSubscription) is reached through a void* that UBSan's vptr check
// rejects ("does not point to an object of type 'LCMMHSubscription'") when the subscription is
// created in one translation unit and dispatched from LCM's handler; this adapter decodes the
// generated C++ type itself and has nothing polymorphic in it.
#pragma once

#include <lcm/lcm-cpp.hpp>
#include <lcm/lcm.h>

namespace wb::trial {

// Fn is called with every message of `channel` that decodes; one that does not is dropped (a
// lockstep peer then times out naming what it waited for).
template <class Msg, class T, void (T::*Fn)(const Msg&)>
void subscribe_decoded(lcm::LCM& lcm, const char* channel, T* obj) {
    lcm_subscribe(
        lcm.getUnderlyingLCM(), channel,
        [](const lcm_recv_buf_t* rb, const char*, void* user) {
            Msg m;
            if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
            (static_cast<T*>(user)->*Fn)(m);
        },
        obj);
}

}  // namespace wb::trial
