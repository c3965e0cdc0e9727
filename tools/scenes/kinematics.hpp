// Kinematics and scene checks of the mechfab example generator.
//
// Every moving rigid body b has a pose q_b = (tx, ty, th): a rest-world
// point p of the body moves to R(th) p + (tx, ty).  The constraints
// (hinges, motors, gear ratios, still parts, sliders, pins in slots) are
// solved by Gauss-Newton with an analytic Jacobian, warm-started along t.
// Units: metres, radians, seconds.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "design.hpp"

namespace mechfab::scenes {

// One sparse Jacobian row: (column, value) in insertion order (a Python dict).
struct SparseRow {
  std::vector<std::pair<int, double>> items;
  // Value at column k, 0 when absent (dict.get(k, 0.0)).
  double get(int k) const;
  // Set column k (insert at the end when new).
  void set(int k, double v);
};

// Gaussian elimination with partial pivoting; throws std::domain_error on a
// (numerically) zero pivot (Python's ZeroDivisionError).
std::vector<double> solve_linear(std::vector<std::vector<double>> A, const std::vector<double>& b);

// Poses of all rigid bodies of a design as functions of time.
class Kinematics {
 public:
  explicit Kinematics(const Design& sc);

  // Column of the pose of a body in q; -1 for the background (body 0).
  int col(int body) const;
  // World position of rest-world point p of the body whose pose is at q[c].
  static P xform(const std::vector<double>& q, int c, P p);
  // d X / d th for the same point.
  static P dxform(const std::vector<double>& q, int c, P p);
  // Residuals and Jacobian rows of all constraints at pose q, time t.
  void equations(const std::vector<double>& q, double t, std::vector<double>& res,
                 std::vector<SparseRow>& rows) const;
  // J^T J (dense n x n).
  std::vector<std::vector<double>> normal_matrix(const std::vector<SparseRow>& rows) const;
  // Gauss-Newton from q at time t: (pose, max residual, Jacobian rows).
  std::tuple<std::vector<double>, double, std::vector<SparseRow>> solve(std::vector<double> q,
                                                                        double t,
                                                                        int iters = 30) const;
  // Smallest singular value of the Jacobian (inverse iteration on J^T J).
  double min_singular(const std::vector<SparseRow>& rows) const;

  // Result of a sweep over one period of the main motor.
  struct Sweep {
    std::vector<std::pair<double, std::vector<double>>> poses;  // (t, q)
    double worst_err = 0.0;
    double worst_sv = 0.0;
  };
  // Poses at sc.samples + 1 times over one period.
  Sweep sweep() const;
  // Pose (tx, ty, th) of a body in q (identity for the background).
  Pose body_xform(const std::vector<double>& q, int body) const;

  const Design* sc;
  std::vector<int> bodies;      // moving bodies in first-use order
  std::map<int, int> index;     // body id -> index in bodies
  int n = 0;                    // 3 * number of moving bodies
  const Joint* main = nullptr;  // the first motor (drives the period)
};

// A geom's outline and bounding box at one sample of the sweep.
struct Placed {
  Shape s;
  BBox bb;
};

// One row of the gear table: names, tooth counts, module, clearances.
struct GearRow {
  std::string name1, name2;
  int z1 = 0, z2 = 0;
  double m = 0.0, d_rest = 0.0, d_min = 0.0, flank = 0.0;
};

// Runs every check of a design (static ones, kinematic sweep, collideSet
// assignment, collisions, gears, intents); collects the errors.
class Checker {
 public:
  explicit Checker(Design& sc, bool verbose = true);

  void fail(const std::string& msg);
  void log(const std::string& msg) const;

  void run_sweep();
  void assign_collide_sets();
  void check_sweep_collisions();
  void check_still_parts();
  void check_gears();
  void check_intents();
  void check_readback(const std::string& text);
  // All checks in order; true when there is no error.
  bool run();

  // -- helpers for the scene intents --
  // World position at sample k of the rest-world point p carried by g.
  P point_at(std::size_t k, const Geom& g, P p) const;
  // Outline of g at sample k.
  const Shape& shape_at(std::size_t k, const Geom& g) const;
  // Fraction of sample points of h that g covers at some sample.
  double covers(const Geom& g, const Geom& h) const;
  double covers(const Geom& g, const Geom& h, const std::vector<P>& pts) const;
  // Does p (rest world, carried by h; h = nullptr: fixed) lie inside g at some sample?
  bool ever_inside(const Geom& g, const Geom* h, P p) const;

  Design* sc;
  bool verbose;
  std::vector<std::string> errors;
  std::unique_ptr<Kinematics> kin;
  std::vector<std::pair<double, std::vector<double>>> poses;
  RestShapes rest;                          // rest outline by gid
  std::vector<std::vector<Placed>> frames;  // [sample][gid]

  // Python's Checker.info
  double closure = 0.0;
  std::vector<FourbarRow> fourbars;
  double sweep_residual = 0.0, sweep_min_sv = 0.0;
  std::map<std::pair<std::string, std::string>, double> contacts;
  double ymin = 0.0;
  bool has_extent = false;
  std::array<double, 4> extent{};  // (xmin, ymin, xmax, ymax)
  std::vector<GearRow> gears;
};

// Do g and h overlap at some sample of the sweep?
bool overlaps_sometime(const Checker& chk, const Geom& g, const Geom& h);
// Bounding-box size (w, h) of the path of rest-world point p of g.
std::pair<double, double> travel(const Checker& chk, const Geom& g, P p);
// Angle of g's body at sample k.
double body_angle(const Checker& chk, std::size_t k, const Geom& g);
// Rest-world sample points of a geom: thinned outline vertices + interior grid.
std::vector<P> sample_points(const Geom& g, int n = 6);
// Distance between two gear outlines turned by th1, th2 about their centres.
double gap_at(const Shape& r1, P c1, double th1, const Shape& r2, P c2, double th2);
// Smallest gap while gear 1 turns 'pitches' pitches and gear 2 follows.
double rolling_clearance(const Shape& r1, P c1, const GearSpec& s1, const Shape& r2, P c2,
                         const GearSpec& s2, double offset2, int n = 40, double pitches = 2.0);
// Pose of a rotation by th about point c.
Pose rot_about(P c, double th);

// Part counts of a design (the base box is not a part).
struct Counts {
  int geoms = 0, bodies = 0, hinges = 0, fixjoints = 0, motors = 0, bg_hinges = 0, base = 0;
};
Counts counts(const Design& sc);

}  // namespace mechfab::scenes
