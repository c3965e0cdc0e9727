#pragma once
/// The pipeline: stages in order, what `build` runs and what it reports.
#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mechfab/print_estimate.hpp"
#include "mechfab/chassis.hpp"
#include "mechfab/error.hpp"
#include "mechfab/geometry.hpp"
#include "mechfab/kit.hpp"
#include "mechfab/layout.hpp"
#include "mechfab/observations.hpp"
#include "mechfab/read_scene.hpp"
#include "mechfab/scene.hpp"
#include "mechfab/scene_json.hpp"
#include "mechfab/trajectory.hpp"
#include "mechfab/verify.hpp"

namespace mechfab {

/// The stages of `mechfab build`, in order. Their names are part of the CLI contract.
enum class Stage { Read, Simulate, Analyze, Layout, Geometry, Chassis, Verify };
inline constexpr std::array kAllStages{Stage::Read,     Stage::Simulate, Stage::Analyze, Stage::Layout,
                                       Stage::Geometry, Stage::Chassis,  Stage::Verify};

[[nodiscard]] std::string_view to_string(Stage stage);
[[nodiscard]] std::optional<Stage> stage_from_string(std::string_view name);

/// How a scene is found and prepared: shared by `inspect`, `build` and `convert`.
struct LoadOptions {
  std::filesystem::path input;
  ReadOptions read;
  SceneSettings settings;                          ///< from the command line
  std::optional<std::filesystem::path> settings_file;  ///< explicit sidecar
  bool use_sidecar = true;  ///< load `<scene>.mechfab.json` when it exists
  double size_mm = 150.0;   ///< the model is scaled so its bounding box fits this square
};

struct LoadedScene {
  Scene scene;
  SceneFormat format = SceneFormat::Phn;
  std::optional<std::filesystem::path> settings_used;  ///< the sidecar that was applied
};

/// Reads, validates and applies exclusions. Warnings go to `diagnostics`.
[[nodiscard]] Result<LoadedScene> load_scene(const LoadOptions& options, Diagnostics& diagnostics);

/// Counts and scale of a scene, as reported in `summary.json` under "scene".
struct SceneSummary {
  int parts = 0;             ///< fabricated moving geoms: not excluded, body != 0
  int background_geoms = 0;  ///< fabricated geoms of the background (body 0): chassis base
  int hinges = 0;
  int fixjoints = 0;
  int motors = 0;
  int bodies = 0;            ///< distinct moving rigid bodies among the parts
  int excluded = 0;
  int boxes = 0;
  int circles = 0;
  int polygons = 0;
  int planes = 0;
  double scale_mm_per_m = 0.0;  ///< 0 when there is nothing to scale
  Vec2 size_mm;                 ///< fabricated geoms' bounding box at rest, after scaling
};

[[nodiscard]] SceneSummary summarize_scene(const Scene& scene, double size_mm);

enum class StageStatus { Done, Failed };
[[nodiscard]] std::string_view to_string(StageStatus status);

struct StageReport {
  Stage stage = Stage::Read;
  StageStatus status = StageStatus::Done;
  std::string message;
  double time_ms = 0.0;
};

struct BuildOptions {
  LoadOptions load;
  std::filesystem::path out_dir;
  std::optional<Stage> stop_after;  ///< run up to and including this stage; all when empty
  bool gravity = true;              ///< `--no-gravity`
  double max_time_s = 30.0;         ///< `--max-time-s`: simulation limit when no period is found
  double sample_mm = 0.2;           ///< `--sample-mm`: max relative motion between frames, print mm
  double axle_mm = 5.0;             ///< `--axle-mm`: axle diameter at print scale
  double solver_time_s = 30.0;      ///< `--solver-time-s`: bound on the depth solver
  LayoutMode layout_mode = LayoutMode::Inclusion;  ///< `--layout inclusion|layering`
  DepthSolver solver = DepthSolver::Z3;             ///< `--solver z3|cbc`
  std::optional<std::filesystem::path> constraints_file;  ///< `--constraints FILE`: forced rules
  double thickness_mm = 2.0;        ///< `--thickness-mm`: one level's thickness t
  double spacing_mm = 0.4;          ///< `--spacing-mm`: gap s between consecutive levels
  double clearance_mm = 0.4;        ///< `--clearance-mm`: in-plane gap kept from every carving sweep
  double min_wall_mm = 0.8;         ///< `--min-wall-mm`: thinnest printable wall
  double chassis_res_mm = 2.0;      ///< `--chassis-res-mm`: topology optimisation grid
  DriveKind drive = DriveKind::Handle;  ///< `--drive handle|socket|none`: what turns the print
  /// Called as each stage starts (the CLI draws a progress line on a terminal).
  std::function<void(Stage)> progress;
  /// How far the running stage has come (0 to 1), where the stage says so (simulate,
  /// geometry, chassis, verify); reset to 0 as each stage starts.
  Progress stage_fraction;
  /// Called as each stage ends, with its report (the CLI prints it, and the warnings so
  /// far, at once: a long build shows where it is).
  std::function<void(const StageReport&)> stage_done;
  double bed_x_mm = 200.0;          ///< `--bed-mm X[xY]`: the printer's bed
  double bed_y_mm = 200.0;
  /// `--time-limit-s`: bound on the whole build (0 = none). When it runs out the build stops
  /// with ErrorCode::TimeLimit naming the stage it interrupted, and writes nothing.
  double time_limit_s = 0.0;
  /// `--estimate-print`: slice mechanism.3mf with PrusaSlicer, when it is installed, for its
  /// print time and filament (at most 120 s, and never past `time_limit_s`).
  bool estimate_print = false;
  /// `--print in-place|kit`: the mechanism printed assembled (mechanism.3mf, with supports),
  /// or, besides, as a kit of pieces that print flat without support (kit.json, kit.3mf,
  /// kit/), made from the same verified solids.
  PrintMode print = PrintMode::InPlace;
  KitOptions kit;            ///< `--kit-fit-mm`, `--kit-peg-mm`: the kit's fits
  double kit_gap_mm = 5.0;   ///< `--kit-gap-mm`: between the pieces on a plate, and from its edges
};

/// The options of every stage of a build, converted from print millimetres to scene metres
/// with the scene's scale where a stage works in scene units; `geometry` is filled once and
/// copied into `chassis` and `verify`. `deadline` (the build's `--time-limit-s`) goes to the
/// stages that check it. `build`, the tests and the benchmarks all use this one.
struct StageOptions {
  SimulateOptions simulate;
  AnalyzeOptions analyze;
  SolveOptions solve;  ///< `time_limit_s` = `--solver-time-s`; the build lowers it to the time left
  GeometryOptions geometry;
  ChassisOptions chassis;
  VerifyOptions verify;
};
[[nodiscard]] StageOptions stage_options(const SceneSummary& summary, const BuildOptions& options,
                                         const Deadline& deadline = {});

/// What a build did; `summary.json` is this, serialized.
struct BuildReport {
  std::filesystem::path input;
  SceneFormat format = SceneFormat::Phn;
  Scene scene;
  SceneSummary summary;
  std::vector<std::string> warnings;  ///< "file:line:col: message" of every warning
  std::vector<StageReport> stages;
  std::vector<std::string> outputs;   ///< files written, relative to the output folder
  std::optional<Error> not_fabricable;  ///< set when the scene cannot be fabricated (exit 3)
  /// Colliding outlines that interpenetrated at rest and were settled apart before the
  /// motion (the trajectory's `settled` says how far), or that stayed (then `not_fabricable`).
  std::vector<RestOverlap> rest_overlaps;
  bool rest_overlaps_stay = false;
  std::optional<Trajectory> trajectory;      ///< simulate
  std::optional<Observations> observations;  ///< analyze
  std::optional<Orientation> orientation;    ///< layout (graph orientation)
  std::optional<Layout> layout;              ///< layout (depth intervals)
  std::optional<Geometry> geometry;          ///< geometry (part solids and meshes)
  std::optional<Chassis> chassis;            ///< chassis (present or not, and why)
  std::optional<Verification> verification;  ///< verify
  HingeSupport hinges;
  /// An infeasible layout (inclusion mode): the design changes after which one exists.
  std::optional<LayoutRepairs> layout_repairs;
  /// A refusal (exit 3) in the maker's terms, whatever the stage: the parts it names (marked
  /// in the report's pictures) and what to change, one sentence each (summary.json `refusal`).
  std::vector<NodeId> refused_parts;
  std::vector<std::string> what_to_change;
  /// `--estimate-print`: PrusaSlicer's estimate for mechanism.3mf, or why there is none.
  std::optional<PrintEstimate> print_estimate;
  std::string print_estimate_skipped;
  /// `--print kit`: the kit made from the verified solids (its `problems`, when any, are the
  /// refusal's).
  std::optional<Kit> kit;
  double orient_ms = 0.0;
  int layout_retries = 0;
  LayoutMode layout_mode = LayoutMode::Inclusion;
  std::vector<ForcedRule> forced;
  double thickness_mm = 2.0;
  double spacing_mm = 0.4;
  double sample_mm = 0.0;
  double clearance_mm = 0.4;
  double min_wall_mm = 0.8;
  double total_ms = 0.0;
  double export_ms = 0.0;
};

/// What the settling phase found: the colliding outlines that interpenetrated at rest, and
/// whether they stayed so after settling (then the simulation is refused).
struct SettledStart {
  std::vector<RestOverlap> overlaps;
  bool stay = false;
};

/// The simulate stage as the build runs it: outlines that push each other but overlap at
/// rest (rest_overlaps) are settled apart first, and the motion starts from the settled poses,
/// with a warning naming them and how far each geom moved. Overlaps that stay are
/// NotFabricable (rest_overlap_error); `start` says which, in either case.
[[nodiscard]] Result<Trajectory> simulate_settled(const Scene& scene, const SimulateOptions& options,
                                                  double scale_mm_per_m, SettledStart& start,
                                                  Diagnostics& diagnostics);

/// Runs the stages and writes `out_dir/summary.json` and each stage's outputs, every file
/// under a temporary name renamed when complete. Bad input: an error and no file at all.
[[nodiscard]] Result<BuildReport> run_build(const BuildOptions& options, Diagnostics& diagnostics);

/// `summary.json` (schema mechfab.summary/1).
[[nodiscard]] std::string summary_to_json(const BuildReport& report);

/// What `inspect --json` prints: {input, scene} in the summary's form.
[[nodiscard]] std::string inspect_to_json(const std::filesystem::path& input, SceneFormat format,
                                          const SceneSummary& summary, const std::vector<std::string>& warnings);

/// Writes files under temporary names and renames them all into place on `commit`; files
/// not committed are removed when the set is destroyed, and so are the folders the set
/// created for them (the output folder included) when they are left empty.
class OutputSet {
 public:
  explicit OutputSet(std::filesystem::path dir) : dir_(std::move(dir)) {}
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet();
  /// Creates the folder, and the subfolders of a name such as "parts/gear.stl", if needed
  /// and writes `name` under a temporary name. `name` is relative, without "." or "..".
  [[nodiscard]] Result<void> add(const std::string& name, std::string_view bytes);
  [[nodiscard]] Result<void> commit();
  [[nodiscard]] const std::vector<std::string>& names() const { return names_; }

 private:
  std::filesystem::path dir_;
  std::vector<std::string> names_;
  std::vector<std::filesystem::path> created_dirs_;  ///< in creation order: parents first
  bool committed_ = false;
};

/// Writes one file atomically (temporary name, then rename).
[[nodiscard]] Result<void> write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

/// Warnings as "location: message" lines.
[[nodiscard]] std::vector<std::string> warning_lines(const Diagnostics& diagnostics);

}  // namespace mechfab
