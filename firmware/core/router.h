// The move-aware router: K FIR classes, each target increment routed whole to one by its size.
//
//   x ──► d = x − x_prev ──► class k: edges[k−1] < |d| ≤ edges[k]  ──► u_k ← u_k + d
//                                                                     │ (K − 1 edges [steps])
//   y = Σ_k h_k * u_k   (class 0 first: y = y_0, then y = y + y_k)    ▼
//
// Class 0 starts at the reference (u_0 = value), every other class at 0, so Σ_k u_k is the
// target and, every h_k summing to one, y reaches it once every class has been still for its
// length. A new target mid-move is one more increment. The arithmetic is flyingbelt's
// RouterStream (float32 d, float32 levels u_k, each class the float32 FIR of fir.h); with K = 1
// the class is fed x itself and the router is the single FIR bit for bit.
//
// Bounded work and memory: all classes share one pool of kMaxTaps taps and kMaxTaps history
// samples (32 KiB, as the single FIR it replaces), so a tick costs at most Σ n_k ≤ kMaxTaps
// multiply-adds. A class whose input has not changed for n_k ticks holds a history of one value,
// so its output cannot change either: it is not recomputed (bit-exact, it is the same sum).
//
// Re-basing whole turns (controller.h): shift(d) moves class 0 and the previous target by −d.
// level(rev) keeps every class's level within a turn: whole turns move from class k ≥ 1 (its
// level and history) into class 0 — the sum, and so the output, is unchanged (to float32
// rounding) — so no class drifts away when, say, large moves go one way and small ones back.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "constants.h"

namespace fb {

constexpr size_t kMaxClasses = 3;  // router classes (edges: kMaxClasses − 1)

class Router {
 public:
  // K classes: taps[] holds class 0's n[0] taps, then class 1's, …; Σ n ≤ kMaxTaps (more is
  // cut); edges [steps] increasing. The history is reset to value (see reset()).
  void set(const float* taps, const uint32_t* n, uint32_t k, const uint32_t* edges,
           float value);
  float step(float x);      // route the change since the last target, y = Σ_k h_k * u_k
  void reset(float value);  // at rest at value: u_0 = value, u_k = 0 (k ≥ 1), histories alike
  void shift(float d);      // re-basing: the target moves by −d (class 0 and the previous one)
  void level(float rev);    // whole turns from classes k ≥ 1 into class 0 (|u_k| < rev)
  size_t classes() const { return k_; }
  size_t size() const;      // Σ n_k: the taps of all classes
  float level_of(size_t k) const { return k < k_ ? c_[k].u : 0.0f; }

 private:
  struct Class {
    size_t off = 0, n = 1, head = 0;
    float u = 0.0f;      // the class's input level
    float y = 0.0f;      // its last output
    float last = 0.0f;   // its last input, pushed `run` times in a row
    size_t run = 0;
  };
  float step_class(Class& c, float x);
  void shift_class(Class& c, float d);
  size_t route(float d) const;

  float taps_[kMaxTaps] = {1.0f};
  float ring_[kMaxTaps] = {0.0f};
  Class c_[kMaxClasses];
  float edges_[kMaxClasses - 1] = {};
  size_t k_ = 1;
  float previous_ = 0.0f;
};

}  // namespace fb
