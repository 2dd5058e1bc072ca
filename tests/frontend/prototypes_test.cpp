#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <set>

#include "core/error.hpp"
#include "face/procrustes.hpp"
#include "frontend/prototypes.hpp"
#include "test_paths.hpp"

using namespace talkhead;

namespace {

// A synthetic 68-point face in dlib's numbering: the mouth opens by `opening` (inner and
// outer lips apart), the eyes by `eyes`; the jaw drops with the mouth as a real one does.
Shape face(double opening, double eyes = 1.0) {
  Shape s(68, 2);
  auto on_ellipse = [&](int first, int last, double cx, double cy, double rx, double ry, double from, double to) {
    for (int k = first; k <= last; ++k) {
      const double t = from + (to - from) * (k - first) / std::max(1, last - first);
      s(k, 0) = cx + rx * std::cos(t);
      s(k, 1) = cy + ry * std::sin(t);
    }
  };
  const double pi = std::acos(-1.0);
  on_ellipse(0, 16, 0, 0, 60, 70 + 0.5 * opening, pi, 0);            // jaw, chin down
  for (int k = 0; k <= 16; ++k) s(k, 1) = std::abs(s(k, 1));
  on_ellipse(17, 26, 0, -45, 45, 5, pi, 2 * pi);                       // brows
  on_ellipse(27, 35, 0, -10, 8, 20, -pi / 2, pi / 2);                  // nose
  on_ellipse(36, 41, -25, -30, 10, 3 * eyes, 0, 2 * pi * 5 / 6);       // eyes
  on_ellipse(42, 47, 25, -30, 10, 3 * eyes, 0, 2 * pi * 5 / 6);
  on_ellipse(48, 59, 0, 35, 22, 6 + opening / 2, pi, 3 * pi - pi / 6);  // outer lips
  on_ellipse(60, 67, 0, 35, 15, 1 + opening / 2, pi, 3 * pi - pi / 4);  // inner lips
  return s;
}

Shape moved(const Shape& s, double scale, double angle, double tx, double ty) {
  Similarity t{scale * std::cos(angle), scale * std::sin(angle), tx, ty};
  return t.apply(s);
}

}  // namespace

TEST(Prototypes, CandidatesPerPhoneAreDeterministicForASeed) {
  Corpus c = scan_corpus(test::mini_corpus());
  std::vector<SentenceFiles> some(c.sentences.begin(), c.sentences.begin() + 5);
  auto data = prepare(some, {}, Cache(), false).sentences;
  const auto a = draw_prototype_candidates(data, {});
  const auto again = draw_prototype_candidates(data, {});
  ASSERT_EQ(a.size(), again.size());
  PrototypeOptions other;
  other.seed = 2;
  const auto b = draw_prototype_candidates(data, other);
  bool differs = false;
  std::set<std::pair<std::size_t, std::size_t>> seen;
  for (std::size_t g = 0; g < a.size(); ++g) {
    EXPECT_EQ(a[g].candidates, again[g].candidates) << a[g].phone;
    differs |= a[g].candidates != b[g].candidates;
    const std::size_t quota = 4;  // per_phone's and silence's default
    EXPECT_EQ(a[g].keep, std::min(quota, a[g].candidates.size())) << a[g].phone;
    EXPECT_LE(a[g].candidates.size(), 3 * quota) << a[g].phone;
    for (const auto& f : a[g].candidates) {
      EXPECT_EQ(data[f.sentence].labels[f.frame].phone, a[g].phone);
      EXPECT_TRUE(seen.insert({f.sentence, f.frame}).second) << "a frame drawn twice";
    }
  }
  EXPECT_TRUE(differs);
  // One candidate per prototype: the plain random draw.
  PrototypeOptions one;
  one.candidates = 1;
  const auto plain = draw_prototype_candidates(data, one);
  for (const auto& g : plain) EXPECT_EQ(g.candidates.size(), g.keep) << g.phone;
  for (auto& d : data) d.labels.clear();
  const auto unlabelled = draw_prototype_candidates(data, {});
  ASSERT_EQ(unlabelled.size(), 1u);
  EXPECT_EQ(unlabelled[0].keep, 184u);
  std::size_t frames = 0;
  for (const auto& d : data) frames += d.frames;
  EXPECT_EQ(unlabelled[0].candidates.size(), std::min<std::size_t>(3 * 184, frames));
  one.candidates = 0;
  EXPECT_THROW(draw_prototype_candidates(data, one), InputError);
  one.candidates = 21;
  EXPECT_THROW(draw_prototype_candidates(data, one), InputError);
}

// Known answer: three closed mouths, three open ones and one failed markup (a mouth three
// times wider open than any other), all in one group of two. The cover keeps one of each
// cluster and never the odd one; moving, turning and scaling the faces, and blinking, do not
// change it.
TEST(Prototypes, TheCoverKeepsOneMouthOfEachKindAndNotTheOddOne) {
  std::vector<std::optional<Shape>> shapes;
  for (double opening : {0.0, 0.3, 0.1, 12.0, 12.4, 11.8, 36.0}) shapes.push_back(face(opening));
  const std::vector<std::size_t> group(shapes.size(), 0);
  const auto kept = cover_mouth_shapes(shapes, group, {2});
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_LT(kept[0], 3u) << "a closed mouth";
  EXPECT_GE(kept[1], 3u);
  EXPECT_LT(kept[1], 6u) << "an open mouth, not the failed markup";

  std::vector<std::optional<Shape>> posed = shapes;
  for (std::size_t i = 0; i < posed.size(); ++i)
    posed[i] = moved(face(std::array{0.0, 0.3, 0.1, 12.0, 12.4, 11.8, 36.0}[i], i % 2 ? 0.1 : 1.0), 1 + 0.1 * i,
                     0.05 * i - 0.1, 20.0 * i, -7.0 * i);
  const auto kept_posed = cover_mouth_shapes(posed, group, {2});
  ASSERT_EQ(kept_posed.size(), 2u);
  EXPECT_LT(kept_posed[0], 3u);
  EXPECT_GE(kept_posed[1], 3u);
  EXPECT_LT(kept_posed[1], 6u);
}

TEST(Prototypes, TheCoverKeepsEachGroupsQuotaAndOnlyFacesFound) {
  std::vector<std::optional<Shape>> shapes;
  std::vector<std::size_t> group;
  for (int g = 0; g < 3; ++g)
    for (int k = 0; k < 6; ++k) {
      shapes.push_back(face(2.0 * g + 0.5 * k));
      group.push_back(g);
    }
  shapes[7].reset();  // no face found in a candidate of group 1
  const auto kept = cover_mouth_shapes(shapes, group, {2, 5, 0});
  std::map<std::size_t, int> per_group;
  for (std::size_t i : kept) {
    per_group[group[i]]++;
    EXPECT_NE(i, 7u) << "a candidate without a face";
  }
  EXPECT_EQ(per_group[0], 2);
  EXPECT_EQ(per_group[1], 5) << "the five of six found";
  EXPECT_EQ(per_group[2], 0);
  EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));
  EXPECT_EQ(kept, cover_mouth_shapes(shapes, group, {2, 5, 0})) << "deterministic";
  // Fewer than two faces: nothing to compare, each is kept while its group has room.
  std::vector<std::optional<Shape>> lone{std::nullopt, face(1.0), std::nullopt};
  EXPECT_EQ(cover_mouth_shapes(lone, {0, 0, 0}, {3}), std::vector<std::size_t>{1});
}
