// mechfab scene library: the model every scene is designed in (issue 17, item 5).
// It was ported from the Python generators it replaced.
//
// Every scene is designed in WORLD coordinates (metres, y up, angles CCW in
// radians) and converted to Algodoo's local frames by Design (the Python
// Scene class).  The arithmetic of every function follows the Python source
// operation by operation, so that the written .phn text is byte-identical to
// what the Python generators wrote (the bundled examples).  Names are the Python ones (snake_case).
#pragma once

#include <array>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace mechfab::scenes {

// ---------------------------------------------------------------------------
// Python-compatible numerics
// ---------------------------------------------------------------------------

inline constexpr double PI = 3.141592653589793;  // math.pi

// math.radians / math.degrees exactly as CPython computes them.
double radians(double deg);
double degrees(double rad);
// math.hypot of two values as CPython 3.11 computes it (its own correctly
// rounded vector_norm, not libm's hypot).
double hypot(double x, double y);
// Python's float modulo a % b (result has the sign of b).
double py_mod(double a, double b);
// x ** y for floats as CPython computes it (libm pow).  Note: x ** 2 is NOT
// always x * x bit for bit (glibc pow differs in ~0.1% of cases), so port
// 'a ** 2' as py_pow(a, 2.0) and 'a ** 0.5' as py_pow(a, 0.5) (not sqrt).
// The library is compiled with -fno-builtin-{pow,sin,cos,...} so that g++
// neither constant-folds libm calls nor turns pow(x, 2.0) into x * x.
double py_pow(double x, double y);

// ---------------------------------------------------------------------------
// Small 2D vector helpers (points are P)
// ---------------------------------------------------------------------------

// A 2D point or vector (metres).
struct P {
  double x = 0.0;
  double y = 0.0;
  friend bool operator==(const P&, const P&) = default;
};

using Loop = std::vector<P>;        // one closed polygon loop
using Shape = std::vector<Loop>;    // loop 0 outer boundary (CCW), further loops holes (CW)

P add(P a, P b);                // a + b
P sub(P a, P b);                // a - b
P mul(P a, double s);           // a * s
double dot(P a, P b);
double cross(P a, P b);         // z of the 3D cross product
double dist(P a, P b);          // |a - b| (Python's hypot)
P rot(P p, double ang);         // p turned CCW by ang about the origin
// center + r (cos ang, sin ang)
P polar(double r, double ang, P center = {0.0, 0.0});
P lerp(P a, P b, double t);     // a + (b - a) t
double angle_of(P v);           // atan2(v.y, v.x)
// Mirror a point about the vertical line x = x0.
P mirror_x(P p, double x0 = 0.0);
// Intersection of two circles; 'left' picks the solution on the left of the
// directed line c0 -> c1.  Throws std::runtime_error when they do not meet.
P circle_intersection(P c0, double r0, P c1, double r1, bool left = true);

// ---------------------------------------------------------------------------
// Polygon geometry (even-odd rule everywhere)
// ---------------------------------------------------------------------------

// Axis-aligned box (min x, min y, max x, max y), as the Python 4-tuple.
struct BBox {
  double x0 = 0.0;
  double y0 = 0.0;
  double x1 = 0.0;
  double y1 = 0.0;
};

// Pose of a rigid body: a rest-world point p moves to R(th) p + (tx, ty).
struct Pose {
  double tx = 0.0;
  double ty = 0.0;
  double th = 0.0;
};

// Signed area (CCW positive).
double loop_area(const Loop& loop);
// Signed-area centroid of all loops together (holes have negative area):
// (area, centroid).
std::pair<double, P> shape_area_centroid(const Shape& loops);
// Even-odd point in polygon test over all loops.
bool point_in_shape(P p, const Shape& loops);
// Distance from p to the segment ab.
double point_seg_dist(P p, P a, P b);
// Distance from p to the nearest edge of any loop.
double dist_to_boundary(P p, const Shape& loops);
// Twice the signed area of the triangle abc (> 0: c left of a -> b).
double orient(P a, P b, P c);
// Proper crossing of segments ab and cd (touching/collinear -> false).
bool segments_cross(P a, P b, P c, P d);
// Any contact between closed segments ab and cd (used for simplicity).
bool segments_touch(P a, P b, P c, P d, double eps = 1e-12);
// Bounding box of all loops (throws on an empty shape).
BBox shape_bbox(const Shape& loops);
// Distance between two axis-aligned boxes (0 when they intersect).
double bbox_gap(const BBox& b0, const BBox& b1);
// Edges (a, b) of the shape whose bounding box comes within 'margin' of box.
std::vector<std::pair<P, P>> edges_near(const Shape& loops, const BBox& box, double margin);
// True when the two shapes overlap with positive area.
bool shapes_overlap(const Shape& s0, const Shape& s1, const std::optional<BBox>& bb0 = std::nullopt,
                    const std::optional<BBox>& bb1 = std::nullopt);
// Minimum boundary distance of two shapes, 'limit' when farther apart.
double shapes_min_distance(const Shape& s0, const Shape& s1, double limit = 0.5);
// No two non-adjacent edges of the shape touch (within and across loops).
bool loop_is_simple(const Shape& loops);
// Axis-aligned rectangle, CCW.
Loop rect_loop(double cx, double cy, double w, double h);
// Regular n-gon approximating a circle (circumscribed by default).
Loop circle_loop(P center, double r, int n = 64, bool circumscribed = true);
// The shape moved by a body pose (returned unchanged for the identity pose).
Shape place_shape(const Shape& shape, const Pose& pose);

// ---------------------------------------------------------------------------
// Involute spur gear outline
// ---------------------------------------------------------------------------

extern const double PRESSURE_ANGLE;  // radians(20.0)

// inv(a) = tan(a) - a.
double involute_fn(double a);

// Standard full-depth involute spur gear: module m, z teeth, pressure angle
// 20 deg, addendum m, dedendum 1.25 m; 'thin' moves each flank back along its
// normal (backlash).
struct GearSpec {
  double m = 0.0;
  int z = 0;
  double thin = 0.0;
  double r = 0.0;            // pitch radius
  double rb = 0.0;           // base radius
  double ra = 0.0;           // tip radius
  double rf = 0.0;           // root radius
  double pitch_angle = 0.0;  // 2 pi / z

  GearSpec() = default;
  GearSpec(double m_, int z_, double thin_);
  // Half angular thickness of a tooth at radius rho (>= base radius).
  [[nodiscard]] double half_angle(double rho) const;
  // CCW outline; 'phase' is the world angle of the axis of tooth 0.  Throws
  // std::runtime_error for pointed teeth.
  [[nodiscard]] Loop outline(double phase, P center = {0.0, 0.0}, int n_flank = 10) const;
};

// Fraction of a pitch by which the tooth axis phi sits past the line of centres beta.
double tooth_phase_fraction(int z, double phi, double beta);
// Tooth-axis angle of gear 2 so that it meshes centred with gear 1 (tooth axis phi1).
double mating_phase(const GearSpec& spec1, double phi1, P c1, const GearSpec& spec2, P c2);
// Deviation (fraction of a pitch) from the centred meshing condition.
double mesh_phase_error(const GearSpec& spec1, double phi1, P c1, const GearSpec& spec2, double phi2,
                        P c2);
// Centre of gear 2 meshing with gear 1 at the standard distance.
P mesh_centre(const GearSpec& spec1, P c1, const GearSpec& spec2, double direction);

// Normal gap per flank between meshing teeth at rest, and each gear's share.
inline constexpr double GEAR_GAP = 0.025;
inline constexpr double THIN = GEAR_GAP / 2.0;

// ---------------------------------------------------------------------------
// Number formatting for the .phn text
// ---------------------------------------------------------------------------

inline constexpr int ROUND = 10;  // decimals written; every check runs on the rounded values

// round(x, 10) as Python does it (correctly rounded), -0 -> 0.
double rnd(double x);
// Python fmt(): numbers with 10 decimals, trailing zeros stripped, inf as "+inf".
std::string fmt_num(double x);
std::string fmt_num(int x);
std::string fmt_num(bool x);
std::string fmt_vec(const std::vector<double>& v);
std::string fmt_vec(P p);

// ---------------------------------------------------------------------------
// Colours (r, g, b in 0..1)
// ---------------------------------------------------------------------------

struct Color {
  double r = 0.6;
  double g = 0.6;
  double b = 0.6;
};

inline constexpr Color GREY{0.6, 0.6, 0.6};           // default geom colour
inline constexpr Color JOINT_COLOR{0.2, 0.2, 0.2};    // default hinge colour
inline constexpr Color MOTOR_COLOR{0.85, 0.15, 0.15};  // motors drawn red
inline constexpr Color BROWN{0.55, 0.36, 0.20};
inline constexpr Color ORANGE{0.93, 0.55, 0.20};
inline constexpr Color BLUE{0.26, 0.52, 0.82};
inline constexpr Color GREEN{0.38, 0.70, 0.34};
inline constexpr Color RED{0.84, 0.30, 0.33};
inline constexpr Color PURPLE{0.58, 0.42, 0.78};
inline constexpr Color YELLOW{0.96, 0.80, 0.24};
inline constexpr Color TEAL{0.22, 0.68, 0.66};
inline constexpr Color PINK{0.93, 0.52, 0.70};
inline constexpr Color SKY{0.50, 0.76, 0.93};
inline constexpr Color LIME{0.67, 0.82, 0.30};
inline constexpr Color CORAL{0.96, 0.60, 0.45};
inline constexpr Color SLATE{0.45, 0.52, 0.62};
inline constexpr Color DARKBROWN{0.42, 0.27, 0.15};
inline constexpr Color DRIVER{0.36, 0.36, 0.40};  // scissor drivers (excluded from fabrication)
inline constexpr Color CREAM{0.96, 0.91, 0.76};

// ---------------------------------------------------------------------------
// Scene model
// ---------------------------------------------------------------------------

struct Geom;
class Checker;  // the dynamic checker, defined in kinematics.hpp

// body=NEW: the geom gets its own rigid body.
struct NewBody {};
inline constexpr NewBody NEW{};

// Python's body argument: NEW, a Geom (welded to that geom's rigid body) or
// an int body id (0 = background).
class BodyArg {
 public:
  BodyArg(NewBody /*unused*/) : v_(NewBody{}) {}  // NOLINT: implicit on purpose
  BodyArg(const Geom& g) : v_(&g) {}              // NOLINT
  BodyArg(int body) : v_(body) {}                 // NOLINT
  [[nodiscard]] const std::variant<NewBody, const Geom*, int>& value() const { return v_; }

 private:
  std::variant<NewBody, const Geom*, int> v_;
};

// One Algodoo geom (box, circle or polygon).
struct Geom {
  std::string kind;                   // "box" | "circle" | "polygon"
  std::string name;
  Color color;
  int gid = 0;
  int eid = 0;
  int body = 0;                       // 0 = background, else rigid-body id
  P pos{0.0, 0.0};
  double angle = 0.0;
  std::array<double, 2> size{0.0, 0.0};  // box (w, h)
  double radius = 0.0;                // circle
  Shape loops;                        // polygon, LOCAL coordinates
  std::optional<int> collide = 1;     // nullopt: assigned by the kinematic sweep (kinematics.hpp)
  bool glued = false;
  double density = 2.0;
  double friction = 0.5;
  double restitution = 0.2;
  int zdepth = 0;
  std::string role = "part";          // "part" | "base" | "guide" | "still"
  std::optional<GearSpec> gear;       // GearSpec for gears
  double gear_phase = 0.0;            // world angle of the axis of tooth 0
  P gear_center{0.0, 0.0};

  Geom(std::string kind_, std::string name_, Color color_);
  [[nodiscard]] P to_world(P p) const;
  [[nodiscard]] P to_local(P w) const;
  // Outline in world coordinates at rest (list of loops).
  [[nodiscard]] Shape world_shape(int n_circle = 64) const;
  // Is world point w inside the outline with at least 'margin' to the edge?
  // Returns (inside, distance to edge; negative outside).
  [[nodiscard]] std::pair<bool, double> contains(P w, double margin) const;
};

// A hinge motor: (speed rad/s, ccw, torque N*m).
struct Motor {
  double speed = 1.0;
  bool ccw = true;
  double torque = 100.0;
};

// A hinge or fixjoint between g0 and g1 (g1 == nullptr: the background).
struct Joint {
  std::string kind;       // "hinge" | "fix"
  Geom* g0 = nullptr;
  Geom* g1 = nullptr;     // nullptr = background
  P wpos;                 // world anchor at rest
  P p0;                   // local anchors (filled by Design::finish)
  P p1;
  bool motor = false;
  double speed = 1.0;
  double torque = 100.0;
  bool ccw = true;
  int eid = 0;
  Color color{0.25, 0.25, 0.25};

  Joint(std::string kind_, Geom* g0_, Geom* g1_, P wpos_);
};

// One of the four background planes every scene has.
struct Plane {
  int gid = 0;
  int eid = 0;
  P pos;
  double angle = 0.0;
};

// A crank-rocker declared with add_fourbar (world points at rest).
struct Fourbar {
  std::string name;
  P O;        // crank's ground pivot
  P P_;       // crank pin (Python key "P")
  P Q;        // coupler-rocker joint
  P G;        // rocker's ground pivot
  const Geom* crank = nullptr;
  // The point of Python key 'O', 'P', 'Q' or 'G'.
  [[nodiscard]] P at(char key) const;
};

struct SliderSpec {
  Geom* g = nullptr;
  P direction;
};

struct PinSlot {
  Geom* pin = nullptr;
  Geom* slider = nullptr;
  P point;        // point on the slot axis (rest world)
  P direction;    // slot direction
};

// A property the scene is built to show, checked on the kinematic sweep.
using Intent = std::function<std::pair<bool, std::string>(const Checker&)>;

struct IntentSpec {
  std::string description;
  Intent fn;
};

// The Python Scene: geoms and joints in world coordinates plus kinematic
// annotations.  Geoms and joints live in deques so that the Geom& / Joint&
// handed out stay valid; a Design can be moved but not copied.
class Design {
 public:
  std::string name;
  std::string title;
  std::string comment;
  std::deque<Geom> geoms;
  std::deque<Joint> joints;
  std::vector<std::pair<Geom*, Geom*>> meshes;
  // (geom 1, geom 2) -> geom whose body carries both axles
  std::map<std::pair<const Geom*, const Geom*>, const Geom*> mesh_carriers;
  std::vector<Fourbar> fourbars;
  std::vector<SliderSpec> sliders;
  std::vector<PinSlot> pin_slots;
  double period = 2 * PI;  // radians of the main motor for the sweep
  int samples = 72;
  std::vector<const Geom*> exclude;  // geoms listed in the sidecar (drivers)
  std::vector<IntentSpec> intents;
  std::vector<std::string> notes;
  std::vector<Plane> planes;

  Design(std::string name_, std::string title_, std::string comment_);
  Design(const Design&) = delete;
  Design& operator=(const Design&) = delete;
  Design(Design&&) = default;
  Design& operator=(Design&&) = default;
  ~Design() = default;

  // -- geoms ---------------------------------------------------------------
  Geom& box(const std::string& gname, P center, double w, double h, double angle = 0.0,
            Color color = GREY, BodyArg body = NEW, std::optional<int> collide = std::nullopt);
  // Straight bar (box) whose hinge points p, q lie on its axis, 'ext' from the ends.
  Geom& bar(const std::string& gname, P p, P q, double width = 0.25, double ext = 0.15,
            Color color = GREY, BodyArg body = NEW, std::optional<int> collide = std::nullopt);
  Geom& circle(const std::string& gname, P center, double r, Color color = GREY, BodyArg body = NEW,
               std::optional<int> collide = std::nullopt);
  // Polygon given in world coordinates; pos becomes the area centroid.
  Geom& polygon(const std::string& gname, const Shape& world_loops, Color color = GREY,
                BodyArg body = NEW, std::optional<int> collide = std::nullopt);
  // `n_flank` points per flank (GearSpec::outline).
  Geom& gear(const std::string& gname, const GearSpec& spec, P center, double phase, Color color,
             BodyArg body = NEW, std::optional<int> collide = 1, int n_flank = 10);
  // The chassis base: a small brown box glued to the background, collides with nothing.
  Geom& base_box(P center, double w = 1.4, double h = 0.4);

  // -- joints --------------------------------------------------------------
  // Hinge at world point wpos; g1 == nullptr means the background.
  Joint& hinge(Geom& g0, Geom* g1, P wpos, std::optional<Motor> motor = std::nullopt,
               Color color = JOINT_COLOR);
  Joint& hinge(Geom& g0, Geom& g1, P wpos, std::optional<Motor> motor = std::nullopt,
               Color color = JOINT_COLOR);
  Joint& fix(Geom& g0, Geom* g1, P wpos);
  Joint& fix(Geom& g0, Geom& g1, P wpos);

  // -- kinematic annotations (not written to the file) ---------------------
  void mesh(Geom& g1, Geom& g2, const Geom* carrier = nullptr);
  // This part is expected to stay at rest (balanced, untouched).
  void still(Geom& g);
  void slider(Geom& g, P direction);
  void pin_slot(Geom& pin, Geom& slider_geom, P point, P direction);
  void intent(const std::string& description, Intent fn);
  // Crank-rocker: ground pivots O (crank) and G (rocker), crank pin P, coupler-rocker Q.
  void add_fourbar(const std::string& fb_name, P O, P P_, P Q, P G, const Geom& crank_geom);

  // -- finishing -----------------------------------------------------------
  // Convert joint anchors to local coordinates (rounded); round geom poses.
  void finish();
  // Centre of mass of a rigid body made of several geoms.
  [[nodiscard]] P body_com(int body) const;
  // Body ids of all non-background geoms, in order of first appearance.
  [[nodiscard]] std::vector<int> moving_bodies() const;
  [[nodiscard]] std::vector<const Joint*> motors() const;
  // (gid, gid) pairs, both ways, of geoms hinged to each other.
  [[nodiscard]] std::set<std::pair<int, int>> hinged_pairs() const;

 private:
  int next_gid_ = 1;
  int next_eid_ = 100;
  int z_ = 0;
  int new_gid();
  int new_eid();
  Geom& add_geom(Geom g, BodyArg body, std::optional<int> collide);
};

// ---------------------------------------------------------------------------
// .phn writer, read-back parser, sidecar
// ---------------------------------------------------------------------------

// Header comment line naming the generator.
inline constexpr const char* PHN_CREATOR_LINE = "// Algodoo scene created by mechfab tools/scenes";

// The complete .phn text of a finished design (BOM, '\n' line ends); the
// caller writes it to a file (binary mode).
std::string write_phn(const Design& sc);

// One parsed Thyme statement: head ("Scene.addBox", "FileInfo", ...) and its
// properties as raw value text, in file order.
struct PhnStatement {
  std::string head;
  std::vector<std::pair<std::string, std::string>> props;
  // Raw text of a property, nullptr when absent.
  [[nodiscard]] const std::string* get(const std::string& key) const;
};

// Split the text into statements and check the dialect rules (BOM, header,
// '};' terminators, plain decimal numbers).  Returns (statements, errors).
std::pair<std::vector<PhnStatement>, std::vector<std::string>> read_back(const std::string& text);

// Write <out_dir>/<name>.mechfab.json listing sc.exclude; returns the path,
// nullopt when the design excludes nothing.
std::optional<std::string> write_sidecar(const Design& sc, const std::string& out_dir);

// Write a text file byte for byte (no newline translation); throws on failure.
void write_text_file(const std::string& path, const std::string& text);

// ---------------------------------------------------------------------------
// Static checks shared by both generators (the Checker methods that
// need no kinematic sweep).  Each appends its failures to 'errors'.
// ---------------------------------------------------------------------------

inline constexpr double ANCHOR_MARGIN = 0.1;     // hinge anchors at least this far inside outlines
inline constexpr double FIX_MARGIN = 0.02;       // fixjoint anchors (small decorative parts)
inline constexpr double AXLE_CLEARANCE = 0.15;   // still plates keep this far from other hinges
inline constexpr double Y_MIN = 0.5;             // everything stays above this height
inline constexpr double CONFLICT_MARGIN = 0.25;  // closer parts must not share a collide bit

using Errors = std::vector<std::string>;
using Log = std::function<void(const std::string&)>;  // verbose output (may be empty)

// Rest outline of every geom by gid (Checker.rest).
using RestShapes = std::map<int, Shape>;
RestShapes rest_shapes(const Design& sc);

// Pairs (a, b), a before b in sc.geoms, on different bodies and not hinged to
// each other: the pairs that could collide.
std::vector<std::pair<const Geom*, const Geom*>> pair_candidates(const Design& sc);

// ids unique, joints reference existing geoms, background geoms are base/guide.
void check_ids(const Design& sc, Errors& errors);
// Polygons simple, outer loop CCW, holes CW, centroid at the local origin.
void check_polygons(const Design& sc, Errors& errors);
// Anchors inside both outlines and coincident in world coordinates; returns
// the worst anchor distance (Checker.info["closure"]).
double check_joints(const Design& sc, Errors& errors);

// One row of Checker.info["fourbars"].
struct FourbarRow {
  std::string name;
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;  // crank, coupler, rocker, ground
  double s_plus_l = 0.0;
  double p_plus_q = 0.0;
  std::array<double, 2> mus{0.0, 0.0};       // transmission angle extremes, degrees
};
// Grashof crank-rocker with the crank shortest, transmission angle, points on hinges.
std::vector<FourbarRow> check_fourbars(const Design& sc, Errors& errors, const Log& log = {});
// No two geoms that can collide overlap at rest (collide values must be set).
void check_rest_overlaps(const Design& sc, const RestShapes& rest, Errors& errors);
// The written text parses back to the same geoms and joints.
void check_readback(const Design& sc, const std::string& text, Errors& errors);

}  // namespace mechfab::scenes
