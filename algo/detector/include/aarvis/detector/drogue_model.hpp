#pragma once
// The drogue's radial structure (issue 17): the concentric edges that show
// in the image, as fractions of the outer radius, with their polarity.
//
// Why: the pose's range scales with the drogue's apparent outer diameter.
// A drogue whose sky is as bright as its painted rim band shows its outer
// edge weakly and the canopy-to-band edge (91 % of the diameter) strongly;
// a fit that looks for "the outer edge" alone takes the wrong one and the
// range reads 10 % long. Fitting every edge of the model together
// (scale_fit.hpp) cannot slide onto a neighbour: the comb of edge radii
// matches at one scale only.
//
// The outer edge (fraction 1) is implicit and has no polarity: it is
// against the sky, whatever its brightness. The inner edges come from a
// drogue model file (firmware/config, docs/drogue-model.md) or are measured
// from the template bank (ModelBuilder below), whose crops are the drogue's
// bounding square (docs/templates.md): the template's half side is the
// outer radius by construction.
#include <cstdint>

#include "aarvis/imaging/image.hpp"

namespace aarvis::detector {

inline constexpr int kMaxModelEdges = 8;  // inner edges, the outer one besides
// Edge fractions a model may hold: nearer the centre than kMinEdgeFraction
// an edge is a few pixels across at range; nearer the outer edge than
// 1 - kMinEdgeSpacing it cannot be told from it.
inline constexpr float kMinEdgeFraction = 0.06F;
inline constexpr float kMinEdgeSpacing = 0.03F;
inline constexpr float kMaxEdgeFraction = 1.0F - kMinEdgeSpacing;

// Grey level just outside the edge against just inside (angle-averaged).
enum class EdgePolarity : std::int8_t { DarkerOutward = -1, Any = 0, BrighterOutward = 1 };

struct ModelEdge {
  float fraction = 0.0F;  // radius / outer radius
  EdgePolarity polarity = EdgePolarity::Any;
};

struct DrogueModel {
  int inner_count = 0;
  ModelEdge inner[kMaxModelEdges] = {};  // descending fraction
};

enum class ModelError : std::uint8_t {
  Ok,
  TooManyEdges,        // inner_count outside 0 .. kMaxModelEdges
  FractionOutOfRange,  // outside [kMinEdgeFraction, kMaxEdgeFraction]
  NotDescending,       // fractions must fall from the rim inward
  TooClose,            // two edges less than kMinEdgeSpacing apart
  BadPolarity,         // an inner edge must say which way it steps
};
const char* to_string(ModelError e) noexcept;

// Ok, or the first problem and the index of the edge it concerns.
ModelError check_model(const DrogueModel& m, int* bad_edge) noexcept;

// ---- measuring the model from the template bank ----------------------------

inline constexpr int kMaxEdgesPerTemplate = 12;
// Templates with a smaller half side do not resolve the inner edges.
inline constexpr int kMinModelTemplateRadius = 30;

struct TemplateEdges {
  bool usable = false;  // large enough to measure
  float outer_px = 0.0F;  // the outer edge's radius found (or the half side)
  int count = 0;
  ModelEdge edges[kMaxEdgesPerTemplate] = {};
  float step[kMaxEdgesPerTemplate] = {};  // |outside - inside| grey levels
};

// Accumulates the edges of each template of a bank and keeps those seen on
// at least half of the usable templates (and at least two) at the same
// fraction (+-0.025) with the same polarity. Member buffers (~40 KB): one
// instance, init only. No heap, bounded.
class ModelBuilder {
 public:
  void clear() noexcept { count_ = 0; }
  // Measures one template (the drogue's bounding square); false when the
  // builder is full (kMaxTemplates) or the image is empty.
  bool add_template(imaging::ConstImageU8 bounding_square) noexcept;
  int templates() const noexcept { return count_; }
  int usable_templates() const noexcept;
  const TemplateEdges& edges_of(int i) const noexcept { return per_template_[i]; }
  // The edges common to the bank, strongest first if more than
  // kMaxModelEdges, returned in descending fraction. May be empty.
  DrogueModel build() const noexcept;

 private:
  static constexpr int kRays = 64;
  static constexpr int kMaxSamples = 640;  // 0.5 px steps over 320 px
  static constexpr int kCapacity = 16;     // detector::kMaxTemplates
  TemplateEdges measure(imaging::ConstImageU8 img) noexcept;
  int count_ = 0;
  TemplateEdges per_template_[kCapacity] = {};
  float ray_values_[kRays] = {};
  float profile_[kMaxSamples] = {};
};

}  // namespace aarvis::detector
