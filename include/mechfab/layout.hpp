#pragma once
/// The `layout` stage (paper §4.2–4.6): orient the mechanism graph, then solve the integer
/// depth intervals with a proven-optimal total thickness.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mechfab/error.hpp"
#include "mechfab/deadline.hpp"
#include "mechfab/observations.hpp"

namespace mechfab {

enum class RuleKind {
  Include,       ///< a ⊃ b: l_a < l_b and h_a > h_b
  LayerOverlap,  ///< l_a > h_b + 1 or l_b > h_a + 1
  LayerHinge,    ///< l_a = h_b + 1 or l_b = h_a + 1
  Interact,      ///< l_a = l_b or l_a = h_b or h_a = l_b or h_a = h_b
  /// a and b lie on one side of `pivot`: both below it (h_a < l_p and h_b < l_p) or both
  /// above it (l_a > h_p and l_b > h_p). Parts layered with a part on a background hinge
  /// whose paths cross that hinge: the chassis axle then reaches the part from the other side.
  SameSide,
  /// l_a ≤ h_b and l_b ≤ h_a: a contact whose parts share any level, not only an end one.
  /// The paper's Interact rule is "more restrictive than it could be" (its §4.4); this one
  /// replaces it only for contacts in a conflict that no free-choice layering resolves, and
  /// the verification checks that every contact is kept in 3D.
  ShareLevel,
  /// h_a < l_b: a lies on levels below b. A part whose path crosses the pivot of a part
  /// turned by a motor on the background stays under it, so that the driven part's shaft
  /// can come out through the top wall to its handle.
  Below,
  /// l_a ≤ h_b + 1 and l_b ≤ h_a + 1: rigid partners (one Algodoo body) on common or
  /// adjacent levels, where they print as one solid. Given to a rigid pair's joint edge that
  /// neither inclusion nor a layering can take (a cross glued onto a hub, its arms at the
  /// level of the sliders they push and the hub below them).
  Fuse,
};

/// One interval rule and the observation that produced it (its provenance).
struct Rule {
  RuleKind kind = RuleKind::Include;
  NodeId a = 0;
  NodeId b = 0;
  std::string reason;
  bool free_choice = false;  ///< an inclusion chosen by the cost heuristic, not forced
  NodeId pivot = 0;          ///< SameSide only: the part both lie beside
};

/// Result of the graph orientation (§4.3).
struct Orientation {
  std::vector<NodeId> nodes;  ///< parts, and the chassis when any rule names it
  std::vector<Rule> rules;
  int restarts = 0;           ///< contradictions resolved by layering
  /// Forced inclusions the orientation could not keep, with the contradiction as reason.
  std::vector<Rule> broken_forced;
  /// The deadline passed before the orientation was done (the rules are then incomplete).
  bool interrupted = false;
};

/// A rule the user forces (`--constraints FILE`, the paper's "user control by editing the
/// constraint graph"): put in before orientation, reported with the result.
struct ForcedRule {
  enum class Kind { Include, Layer, NoInclude };
  Kind kind = Kind::Include;
  NodeId a = 0;  ///< Include: a ⊃ b
  NodeId b = 0;
  std::string source;  ///< e.g. "constraints.json: rules[2]"
};

/// An edge to layer from the start, and why (see `layout_mechanism`).
struct PresetLayering {
  NodeId a = 0;
  NodeId b = 0;
  std::string reason;
};

/// Orients H and O edges (chassis edges first, then H with a constraint, H without, O with,
/// O without), resolving contradictions by layering and restarting, as the paper does.
/// The chassis, when present, is the background wall behind every part: it gets an O edge
/// to each part it has no H, O or C edge with, so that it includes everything it can.
[[nodiscard]] Orientation orient_graph(const Observations& observations,
                                       const std::vector<PresetLayering>& preset = {},
                                       const std::vector<ForcedRule>& forced = {},
                                       const Deadline& deadline = {});

struct Interval {
  int l = 0;
  int h = 0;
  friend bool operator==(const Interval&, const Interval&) = default;
};

enum class LayoutStatus { Optimal, Feasible, Infeasible };
[[nodiscard]] std::string_view to_string(LayoutStatus status);

struct Layout {
  LayoutStatus status = LayoutStatus::Optimal;
  std::map<NodeId, Interval> intervals;
  long objective = 0;   ///< Σ (h − l) of the answer
  long bound = 0;       ///< proven lower bound on the objective (= objective when optimal)
  int components = 0;   ///< independent sub-problems solved
  double solve_ms = 0;
  std::vector<Rule> conflict;  ///< infeasible: a minimal set of rules that cannot hold together
};

enum class DepthSolver {
  Z3,   ///< SMT, bound tightening (default: see docs/performance.md)
  Cbc,  ///< MIP, big-M disjunctions
};

struct SolveOptions {
  double time_limit_s = 30.0;
  DepthSolver solver = DepthSolver::Z3;
  /// The build's deadline (`--time-limit-s`): the orientation checks it per edge and
  /// restart, and layout_mechanism returns TimeLimit once it has passed.
  Deadline deadline;
  /// Stop at the first answer of each component (status Feasible): a feasibility check.
  bool first_answer = false;
  /// An infeasible problem comes back with its minimal conflict (Z3); false where only
  /// feasibility matters (the deletion filtering is most of the time of a small no).
  bool explain = true;
};

/// Solves the depth problem (§4.4–4.5) on each independent component with Z3, tightening
/// the objective bound until unsatisfiable (proven optimum) or the time limit. Infeasible
/// problems come back with status Infeasible and a minimal conflicting rule subset
/// (unsat core, then deletion filtering).
[[nodiscard]] Result<Layout> solve_depths(const Orientation& orientation, const SolveOptions& options);

/// Independent sub-problems: the nodes grouped by the rules that join them, in node order.
[[nodiscard]] std::vector<std::vector<NodeId>> rule_components(const Orientation& orientation);

/// The two back ends behind `solve_depths` (one adapter file each).
[[nodiscard]] Result<Layout> solve_depths_z3(const Orientation& orientation, const SolveOptions& options);
[[nodiscard]] Result<Layout> solve_depths_cbc(const Orientation& orientation, const SolveOptions& options);

/// Orientation + depth solve, with one step beyond the paper: when the depth problem is
/// infeasible and its minimal conflict contains an inclusion that was a free choice of the
/// heuristic, that edge is layered instead and the orientation restarts. Infeasibility
/// that only forced rules explain is reported as such.
enum class LayoutMode {
  Inclusion,  ///< the paper's method (default)
  Layering,   ///< prior-work baseline: every joined or overlapping pair layered, no inclusion
};

/// The baseline's rules: the chassis includes the parts it joins or lies behind (as the
/// sandwich walls do), every other joint is layered by hinge, every overlap by overlap.
[[nodiscard]] Orientation layering_baseline(const Observations& observations);

/// Beyond the paper's §4.3 chassis-detachment rule: the parts whose paths cross the hinge
/// between the chassis and a part P and that end up layered with P cut the chassis axle at
/// their levels. If some lay below P and some above, the piece of axle at P's levels would
/// hold nothing, so they are kept on one side of P (SameSide rules, appended to `o`).
void add_background_axle_sides(const Observations& observations, Orientation& o);

/// The parts whose paths cross the pivot where `part` turns on the background (the
/// detachers of its background hinge), in node order.
[[nodiscard]] std::vector<NodeId> pivot_crossers(const Observations& observations, NodeId part);

struct LayoutResult {
  Orientation orientation;
  Layout layout;
  double orient_ms = 0.0;
  int retries = 0;  ///< free-choice inclusions layered, or contacts relaxed, after an infeasible solve
  /// When the layout is infeasible with the paper's contact rule and the retry with some
  /// contacts relaxed to ShareLevel ran out of time: which, in words (empty otherwise).
  std::string unsettled;
  /// Driven parts whose crossing paths were put below them, and those where that had no
  /// layout (their handles are then refused by the geometry, which says why).
  std::vector<NodeId> drives_cleared;
  std::vector<NodeId> drives_blocked;
};
/// `driven`: the parts a motor turns on the background, whose shafts come out through the
/// top wall to a handle. Once a layout is found, the parts whose paths cross such a pivot
/// are asked to lie below the driven part (Below rules) and the depths are solved again;
/// the first answer stays where that is infeasible.
[[nodiscard]] Result<LayoutResult> layout_mechanism(const Observations& observations, const SolveOptions& options,
                                                    LayoutMode mode = LayoutMode::Inclusion,
                                                    const std::vector<ForcedRule>& forced = {},
                                                    const std::vector<NodeId>& driven = {});

/// A change to the design that undoes one observation: the way out of an infeasible layout
/// that a maker can make in Algodoo (issue 18, item 2).
struct DesignChange {
  enum class Kind {
    NoContact,   ///< a and b no longer touch
    NoOverlap,   ///< a and b no longer pass over each other (nor erase, nor cross a hinge of, the other)
    NoCrossing,  ///< the path of `by` no longer crosses the hinge of a and b
  };
  Kind kind = Kind::NoContact;
  NodeId a = 0;
  NodeId b = 0;
  NodeId by = 0;  ///< NoCrossing only
  friend bool operator==(const DesignChange&, const DesignChange&) = default;
};

/// The change in a maker's words.
[[nodiscard]] std::string describe(const DesignChange& change);

struct RepairOptions {
  double budget_s = 8.0;  ///< wall time for the whole search (and never past the deadline)
  double solve_s = 2.0;   ///< time limit of each layout tried (its orientation and solves)
  int max_changes = 2;    ///< pairs of changes are tried when no single one is enough
};

struct LayoutRepairs {
  /// The changes considered: the contacts, overlaps and hinge crossings among the parts of
  /// the minimal conflict.
  std::vector<DesignChange> candidates;
  /// The smallest sets of candidates after each of which a layout exists (all of one size).
  std::vector<std::vector<DesignChange>> repairs;
  int tried = 0;         ///< layouts solved
  bool stopped = false;  ///< the budget or the deadline ended the search early
};

/// The candidate changes of an infeasible layout (see LayoutRepairs::candidates).
[[nodiscard]] std::vector<DesignChange> repair_candidates(const Observations& observations, const Layout& infeasible);

/// Solves the layout again with each candidate change undone, then (when none is enough)
/// with each pair: the smallest repairs, within `repair`'s budget.
[[nodiscard]] Result<LayoutRepairs> layout_repairs(const Observations& observations, const Layout& infeasible,
                                                   const SolveOptions& options, LayoutMode mode = LayoutMode::Inclusion,
                                                   const std::vector<ForcedRule>& forced = {},
                                                   const RepairOptions& repair = {});

/// Independent checker: the first rule the intervals violate, in words; nullopt when all
/// hold. Used on every answer (a violation is an internal error).
[[nodiscard]] std::optional<std::string> check_layout(const Orientation& orientation, const Layout& layout);

/// Hinges among the joints (H pairs held by a hinge, not only fixed joints), and how many of
/// them became an inclusion: the including part then holds the axle on both sides.
struct HingeSupport {
  int total = 0;
  int both_sides = 0;
};
[[nodiscard]] HingeSupport hinge_support(const Observations& observations, const Orientation& orientation);

/// A rule in words: "P5 ⊃ P6", "P7 layered with P8 (overlap)", ...
[[nodiscard]] std::string describe(const Rule& rule);

}  // namespace mechfab
