#include <algorithm>
#include <cmath>

#include "engine/control.h"

namespace furrow {

IncrementCoefficients PidIncrement(const PidGains& gains, double period_s) {
  const double d = gains.td_s / period_s;
  IncrementCoefficients c;
  c.c0 = gains.kp * (1 + period_s / gains.ti_s + d);
  c.c1 = -gains.kp * (1 + 2 * d);
  c.c2 = gains.kp * d;
  return c;
}

IncrementalPid::IncrementalPid(const PidGains& gains, double period_s)
    : c_(PidIncrement(gains, period_s)) {}

double IncrementalPid::Update(double error) {
  u_ = std::clamp(u_ + c_.c0 * error + c_.c1 * e1_ + c_.c2 * e2_, -1.0, 1.0);
  e2_ = e1_;
  e1_ = error;
  return u_;
}

void IncrementalPid::Reset(double u, double error) {
  u_ = std::clamp(u, -1.0, 1.0);
  e1_ = e2_ = error;
}

int SwitchingCase(double e, double de, double dde, double zero_band) {
  if (std::abs(e) < zero_band || std::abs(de) < zero_band || std::abs(dde) < zero_band) return 0;
  const bool growing = (de > 0) == (e > 0);
  const bool dde_with_e = (dde > 0) == (e > 0);
  if (growing) return dde_with_e ? 1 : 2;
  return dde_with_e ? 3 : 4;
}

SwitchingPid::SwitchingPid(const SwitchingPidParams& params, double period_s)
    : p_(params),
      period_s_(period_s),
      fallback_(PidIncrement(params.fallback, period_s)),
      filter_alpha_(params.filter_time_constant_s > 0
                        ? 1 - std::exp(-period_s / params.filter_time_constant_s)
                        : 1.0) {}

double SwitchingPid::Update(double error) {
  const double de = error - e1_;
  const double dde = error - 2 * e1_ + e2_;

  const double f = f1_ + filter_alpha_ * (error - f1_);
  const int seen = SwitchingCase(f, f - f1_, f - 2 * f1_ + f2_, p_.zero_band);
  if (seen == case_) {
    candidate_count_ = 0;
  } else {
    candidate_count_ = seen == candidate_ ? candidate_count_ + 1 : 1;
    candidate_ = seen;
    if (candidate_count_ >= p_.hold_samples) {
      case_ = seen;
      candidate_count_ = 0;
    }
  }

  double du = 0;
  switch (case_) {
    case 1:
      du = p_.kp1 * p_.td1_s / period_s_ * dde;
      break;
    case 2:
      du = p_.kp2 * de;
      break;
    case 3:
      du = p_.kp3 * (de + period_s_ / p_.ti3_s * error);
      break;
    case 4:
      du = p_.kp4 * p_.td4_s / period_s_ * dde;
      break;
    default:
      du = fallback_.c0 * error + fallback_.c1 * e1_ + fallback_.c2 * e2_;
      break;
  }
  if (p_.integral_in_every_case && (case_ == 1 || case_ == 2 || case_ == 4)) {
    du += p_.fallback.kp * period_s_ / p_.fallback.ti_s * error;
  }
  u_ = std::clamp(u_ + du, -1.0, 1.0);
  e2_ = e1_;
  e1_ = error;
  f2_ = f1_;
  f1_ = f;
  return u_;
}

void SwitchingPid::Reset(double u, double error) {
  u_ = std::clamp(u, -1.0, 1.0);
  e1_ = e2_ = error;
  f1_ = f2_ = error;
  case_ = candidate_ = candidate_count_ = 0;
}

}  // namespace furrow
