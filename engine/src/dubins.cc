#include "dubins.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace furrow {

namespace {

constexpr double kDroppedPieceM = 1e-9;
// A closed-form word whose end misses the goal by more than this is numerically degenerate.
constexpr double kWordEndM = 1e-6;

enum class Turn { kLeft, kStraight, kRight };

// One word: its three pieces and their lengths in radii (angles for the turns).
struct Word {
  std::array<Turn, 3> turns;
  std::array<double, 3> lengths;
};

double Mod2Pi(double a) {
  const double r = std::fmod(a, 2 * M_PI);
  return r < 0 ? r + 2 * M_PI : r;
}

// A turn's angle in [0, 2 pi): one a rounding error short of a full circle is none.
double TurnAngle(double a) {
  const double r = Mod2Pi(a);
  return r > 2 * M_PI - 1e-12 ? 0.0 : r;
}

// The six words in the normalised frame: d the distance in radii, alpha and beta the start and
// goal headings relative to the line between them.
std::vector<Word> ClosedFormWords(double d, double alpha, double beta) {
  using T = Turn;
  const double sa = std::sin(alpha), sb = std::sin(beta);
  const double ca = std::cos(alpha), cb = std::cos(beta);
  const double cab = std::cos(alpha - beta);
  std::vector<Word> words;
  double tmp = 2 + d * d - 2 * cab + 2 * d * (sa - sb);
  if (tmp >= 0) {
    const double th = std::atan2(cb - ca, d + sa - sb);
    words.push_back({{T::kLeft, T::kStraight, T::kLeft},
                     {TurnAngle(-alpha + th), std::sqrt(tmp), TurnAngle(beta - th)}});
  }
  tmp = 2 + d * d - 2 * cab + 2 * d * (sb - sa);
  if (tmp >= 0) {
    const double th = std::atan2(ca - cb, d - sa + sb);
    words.push_back({{T::kRight, T::kStraight, T::kRight},
                     {TurnAngle(alpha - th), std::sqrt(tmp), TurnAngle(-beta + th)}});
  }
  tmp = -2 + d * d + 2 * cab + 2 * d * (sa + sb);
  if (tmp >= 0) {
    const double p = std::sqrt(tmp);
    const double th = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, p);
    words.push_back(
        {{T::kLeft, T::kStraight, T::kRight}, {TurnAngle(-alpha + th), p, TurnAngle(-beta + th)}});
  }
  tmp = -2 + d * d + 2 * cab - 2 * d * (sa + sb);
  if (tmp >= 0) {
    const double p = std::sqrt(tmp);
    const double th = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, p);
    words.push_back(
        {{T::kRight, T::kStraight, T::kLeft}, {TurnAngle(alpha - th), p, TurnAngle(beta - th)}});
  }
  tmp = (6 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8;
  if (std::abs(tmp) <= 1) {
    const double p = Mod2Pi(2 * M_PI - std::acos(tmp));
    const double t = TurnAngle(alpha - std::atan2(ca - cb, d - sa + sb) + p / 2);
    words.push_back({{T::kRight, T::kLeft, T::kRight}, {t, p, TurnAngle(alpha - beta - t + p)}});
  }
  tmp = (6 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8;
  if (std::abs(tmp) <= 1) {
    const double p = Mod2Pi(2 * M_PI - std::acos(tmp));
    const double t = TurnAngle(-alpha - std::atan2(ca - cb, d + sa - sb) + p / 2);
    words.push_back({{T::kLeft, T::kRight, T::kLeft}, {t, p, TurnAngle(beta - alpha - t + p)}});
  }
  return words;
}

// The word's pieces as segments from `from`.
std::vector<Segment> ToSegments(const Pose& from, const std::array<Turn, 3>& turns,
                                const std::array<double, 3>& lengths, double r, SegmentType type,
                                int cell) {
  std::vector<Segment> out;
  Vec2 p = from.position;
  double heading = from.heading_rad;
  for (int k = 0; k < 3; ++k) {
    const double angle_or_length = lengths[k];  // in radii
    if (angle_or_length * r < kDroppedPieceM) continue;
    const Vec2 left(-std::sin(heading), std::cos(heading));
    switch (turns[k]) {
      case Turn::kStraight:
        out.push_back(Segment::Line(
            type, cell, p, p + angle_or_length * r * Vec2(std::cos(heading), std::sin(heading))));
        break;
      case Turn::kLeft:
        out.push_back(
            Segment::Arc(type, cell, p + r * left, r, heading - M_PI / 2, angle_or_length));
        heading += angle_or_length;
        break;
      case Turn::kRight:
        out.push_back(
            Segment::Arc(type, cell, p - r * left, r, heading + M_PI / 2, -angle_or_length));
        heading -= angle_or_length;
        break;
    }
    p = out.back().end;
  }
  return out;
}

}  // namespace

std::vector<Segment> DubinsCurves::Shortest(const Pose& from, const Pose& to, SegmentType type,
                                            int cell) const {
  std::vector<std::vector<Segment>> words = Words(from, to, type, cell);
  return words.empty() ? std::vector<Segment>{} : std::move(words.front());
}

std::vector<std::vector<Segment>> DubinsCurves::Words(const Pose& from, const Pose& to,
                                                      SegmentType type, int cell) const {
  const Vec2 delta = to.position - from.position;
  const double d = delta.norm() / radius_m_;
  if (delta.norm() < kDroppedPieceM &&
      std::abs(WrapAngle(to.heading_rad - from.heading_rad)) < kDroppedPieceM / radius_m_)
    return {{}};
  const double theta = d > 0 ? std::atan2(delta.y(), delta.x()) : 0.0;
  const double alpha = Mod2Pi(from.heading_rad - theta), beta = Mod2Pi(to.heading_rad - theta);
  std::vector<Word> words = ClosedFormWords(d, alpha, beta);
  auto length = [](const Word& w) { return w.lengths[0] + w.lengths[1] + w.lengths[2]; };
  std::sort(words.begin(), words.end(),
            [&](const Word& a, const Word& b) { return length(a) < length(b); });
  std::vector<std::vector<Segment>> out;
  for (const Word& w : words) {
    std::vector<Segment> segments = ToSegments(from, w.turns, w.lengths, radius_m_, type, cell);
    const Vec2 end = segments.empty() ? from.position : segments.back().end;
    const double end_heading =
        segments.empty() ? from.heading_rad : segments.back().HeadingAt(segments.back().length_m);
    if ((end - to.position).norm() > kWordEndM ||
        std::abs(WrapAngle(end_heading - to.heading_rad)) > kWordEndM / radius_m_)
      continue;
    out.push_back(std::move(segments));
  }
  return out;
}

}  // namespace furrow
