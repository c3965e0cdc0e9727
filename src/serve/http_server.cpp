// `mechfab serve`: the local web app (issue 18, item 5). The only file that includes
// cpp-httplib (its JSON answers through nlohmann-json, as src/io/ writes the dumps). Each build is the CLI (`mechfab build ... --quiet` is not used: its stage
// lines are the progress) in a child process of its own, spawned with posix_spawn, its
// output in the job's folder.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string_view>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "mechfab/serve.hpp"

extern char** environ;

namespace mechfab {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr std::string_view kStages[] = {"read", "simulate", "analyze", "layout", "geometry", "chassis", "verify"};

struct Job {
  pid_t pid = -1;
  fs::path dir;
  Clock::time_point started;
  bool running = true;
  int exit_code = -1;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A number the form sent, in a range, or "" when absent or not one.
std::string number_field(const httplib::Request& req, const char* name, double lo, double hi) {
  if (!req.has_file(name)) return "";
  const std::string v = req.get_file_value(name).content;
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !(x >= lo && x <= hi)) return "";
  return fmt::format("{}", x);
}

constexpr std::string_view kPage = R"html(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>mechfab</title>
<style>
body { margin: 0; font: 15px/1.45 system-ui, sans-serif; color: #1f2933; background: #eef1f4; }
header { padding: 16px 24px; background: #22303c; color: #fff; } header h1 { margin: 0; font-size: 22px; }
main { max-width: 820px; margin: 0 auto; padding: 16px; }
section { background: #fff; border: 1px solid #d9dee4; border-radius: 8px; padding: 12px 18px 16px; margin: 0 0 16px; }
#drop { border: 2px dashed #9aa5b1; border-radius: 8px; padding: 28px; text-align: center; }
#drop.over { background: #e6f0ff; border-color: #1f5fd6; }
label { display: inline-block; margin: 8px 16px 0 0; } input[type=number] { width: 6em; }
progress { width: 100%; height: 18px; } #status { white-space: pre-wrap; font-size: 13px; }
#links a { display: inline-block; margin: 4px 14px 4px 0; }
</style></head><body>
<header><h1>mechfab: print your Algodoo mechanism</h1></header>
<main>
<section><form id="form">
<div id="drop"><p>Drop a <b>.phz</b> or <b>.phn</b> scene here, or <input type="file" id="scene" name="scene" accept=".phz,.phn,.json"></p>
<p id="chosen"></p></div>
<label>size (mm) <input type="number" id="size_mm" name="size_mm" min="1" max="10000" step="any" placeholder="150"></label>
<label>clearance (mm) <input type="number" id="clearance_mm" name="clearance_mm" min="0.05" max="5" step="any" placeholder="0.4"></label>
<label>leave out (geom ids, comma separated) <input type="text" id="exclude" name="exclude" size="16"></label>
<label><input type="checkbox" id="kit" name="kit" value="1"> also as a kit: flat pieces that print without support and go together with pegs</label>
<p><button type="submit" id="build">Build</button></p>
</form></section>
<section><h2>Progress</h2><progress id="bar" max="100" value="0"></progress><p id="stage"></p>
<div id="links"></div><pre id="status"></pre></section>
</main>
<script>
(function () {
  var form = document.getElementById('form'), input = document.getElementById('scene'), drop = document.getElementById('drop');
  var bar = document.getElementById('bar'), stage = document.getElementById('stage'), links = document.getElementById('links');
  var status = document.getElementById('status'), chosen = document.getElementById('chosen');
  function show() { chosen.textContent = input.files.length ? input.files[0].name : ''; }
  input.addEventListener('change', show);
  drop.addEventListener('dragover', function (e) { e.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', function () { drop.classList.remove('over'); });
  drop.addEventListener('drop', function (e) {
    e.preventDefault(); drop.classList.remove('over');
    if (e.dataTransfer.files.length) { input.files = e.dataTransfer.files; show(); }
  });
  function link(href, text, download) {
    var a = document.createElement('a'); a.href = href; a.textContent = text;
    if (download) a.setAttribute('download', ''); else a.target = '_blank';
    links.appendChild(a);
  }
  function poll(id) {
    fetch('/api/jobs/' + id).then(function (r) { return r.json(); }).then(function (j) {
      bar.value = j.percent;
      stage.textContent = j.running ? 'running: ' + (j.stage || 'starting') : (j.exit_code === 0 ? 'printable' :
        j.exit_code === 3 ? 'refused: the design cannot be printed as it is (see why below and in the report)' :
        'failed (exit ' + j.exit_code + ')');
      status.textContent = j.log;
      if (j.running) { setTimeout(function () { poll(id); }, 400); return; }
      bar.value = 100;
      links.textContent = '';
      j.files.forEach(function (f) {
        if (f === 'report.html') link('/jobs/' + id + '/report.html', 'the report', false);
        else if (f === 'mechanism.3mf' || f === 'mechanism.stl' || f === 'kit.3mf') link('/jobs/' + id + '/' + f, f, true);
      });
      document.getElementById('build').disabled = false;
    });
  }
  form.addEventListener('submit', function (e) {
    e.preventDefault();
    if (!input.files.length) { stage.textContent = 'choose a scene first'; return; }
    document.getElementById('build').disabled = true;
    links.textContent = ''; status.textContent = ''; bar.value = 0; stage.textContent = 'uploading';
    fetch('/api/build', { method: 'POST', body: new FormData(form) }).then(function (r) {
      return r.json().then(function (j) { return { ok: r.ok, j: j }; });
    }).then(function (x) {
      if (!x.ok) { stage.textContent = x.j.error; document.getElementById('build').disabled = false; return; }
      poll(x.j.id);
    });
  });
})();
</script></body></html>
)html";

class App {
 public:
  explicit App(const ServeOptions& o) : o_(o) {
    char tmpl[] = "/tmp/mechfab-serve-XXXXXX";
    if (const char* d = ::mkdtemp(tmpl)) root_ = d;
  }
  ~App() {
    const std::lock_guard lock(mu_);
    for (auto& [id, job] : jobs_)
      if (job.running && job.pid > 0) {
        ::kill(job.pid, SIGKILL);
        ::waitpid(job.pid, nullptr, 0);
      }
    std::error_code ec;
    if (!root_.empty()) fs::remove_all(root_, ec);
  }

  int run() {
    if (root_.empty()) {
      fmt::print(stderr, "mechfab serve: cannot make a temporary folder\n");
      return 1;
    }
    httplib::Server svr;
    svr.set_payload_max_length(o_.max_upload_bytes + (64u << 10));
    svr.Get("/", [](const httplib::Request&, httplib::Response& res) {
      res.set_content(std::string(kPage), "text/html; charset=utf-8");
    });
    svr.Post("/api/build", [this](const httplib::Request& req, httplib::Response& res) { start(req, res); });
    svr.Get(R"(/api/jobs/(\d+))", [this](const httplib::Request& req, httplib::Response& res) {
      status(std::stoi(req.matches[1]), res);
    });
    svr.Get(R"(/jobs/(\d+)/(.+))", [this](const httplib::Request& req, httplib::Response& res) {
      file(std::stoi(req.matches[1]), req.matches[2], res);
    });
    const int port = o_.port == 0 ? svr.bind_to_any_port("127.0.0.1") : (svr.bind_to_port("127.0.0.1", o_.port) ? o_.port : -1);
    if (port <= 0) {
      fmt::print(stderr, "mechfab serve: cannot listen on 127.0.0.1:{}\n", o_.port);
      return 1;
    }
    // SIGINT and SIGTERM stop the server (and end the running builds, in ~App).
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&stop_signals, &sig);
      svr.stop();
    });
    if (o_.listening) o_.listening(port);
    svr.listen_after_bind();
    ::kill(::getpid(), SIGTERM);  // (wakes the waiter when the server stopped on its own)
    waiter.join();
    return 0;
  }

 private:
  void error(httplib::Response& res, int code, const std::string& why) {
    res.status = code;
    res.set_content(nlohmann::json{{"error", why}}.dump(), "application/json");
  }

  void start(const httplib::Request& req, httplib::Response& res) {
    if (!req.has_file("scene")) return error(res, 400, "no scene was sent");
    const httplib::MultipartFormData scene = req.get_file_value("scene");
    const std::string ext = fs::path(scene.filename).extension().string();
    if (ext != ".phz" && ext != ".phn" && ext != ".json") return error(res, 400, "a scene is a .phz, .phn or .json file");
    if (scene.content.size() > o_.max_upload_bytes)
      return error(res, 413, fmt::format("the scene is larger than {} MB", o_.max_upload_bytes >> 20));
    const std::lock_guard lock(mu_);
    reap();
    for (const auto& [id, job] : jobs_)
      if (job.running) return error(res, 503, "a build is running: try again when it ends");
    const int id = next_++;
    Job job;
    job.dir = root_ / std::to_string(id);
    fs::create_directories(job.dir);
    // The scene keeps its name's stem (the report's title), never its path.
    std::string stem = fs::path(scene.filename).stem().string();
    std::erase_if(stem, [](char c) { return c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20; });
    if (stem.empty() || stem[0] == '.') stem = "scene";
    const fs::path in = job.dir / (stem + ext);
    std::ofstream(in, std::ios::binary).write(scene.content.data(), static_cast<std::streamsize>(scene.content.size()));
    std::vector<std::string> args{o_.cli.string(), "build", in.string(), "-o", (job.dir / "out").string(),
                                  "--time-limit-s", fmt::format("{}", o_.build_time_limit_s), "--estimate-print"};
    if (const std::string v = number_field(req, "size_mm", 1, 10000); !v.empty()) args.insert(args.end(), {"--size-mm", v});
    if (const std::string v = number_field(req, "clearance_mm", 0.05, 5); !v.empty())
      args.insert(args.end(), {"--clearance-mm", v});
    if (req.has_file("kit") && req.get_file_value("kit").content == "1") args.insert(args.end(), {"--print", "kit"});
    if (req.has_file("exclude")) {
      std::string v = req.get_file_value("exclude").content;
      std::erase_if(v, [](char c) { return c == ' '; });
      if (!v.empty() && v.find_first_not_of("0123456789,") == std::string::npos) args.insert(args.end(), {"--exclude", v});
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    const std::string log = (job.dir / "build.log").string();
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);  // (the server blocks SIGINT and SIGTERM for its waiter)
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&job.pid, argv[0], &actions, &attr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    if (rc != 0) return error(res, 500, "the build could not be started");
    job.started = Clock::now();
    jobs_[id] = std::move(job);
    res.set_content(nlohmann::json{{"id", id}}.dump(), "application/json");
  }

  // Collects the builds that ended; kills one that outlived its time limit by 30 s.
  void reap() {
    for (auto& [id, job] : jobs_) {
      if (!job.running) continue;
      int st = 0;
      if (::waitpid(job.pid, &st, WNOHANG) == job.pid) {
        job.running = false;
        job.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      } else if (std::chrono::duration<double>(Clock::now() - job.started).count() > o_.build_time_limit_s + 30.0) {
        ::kill(job.pid, SIGKILL);
      }
    }
  }

  void status(int id, httplib::Response& res) {
    const std::lock_guard lock(mu_);
    reap();
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return error(res, 404, "no such build");
    const Job& job = it->second;
    const std::string log = read_file(job.dir / "build.log");
    int done = 0;
    std::string stage;
    for (const std::string_view s : kStages)
      if (log.find(fmt::format("  {:<9} ", s)) != std::string::npos) ++done, stage = s;
    nlohmann::json files = nlohmann::json::array();
    std::error_code ec;
    for (const char* f : {"report.html", "mechanism.3mf", "mechanism.stl", "kit.3mf", "summary.json"})
      if (!job.running && fs::exists(job.dir / "out" / f, ec)) files.push_back(f);
    const nlohmann::json doc{{"id", id},
                             {"running", job.running},
                             {"exit_code", job.exit_code},
                             {"stage", stage},
                             {"percent", job.running ? 100 * done / 8 : 100},  // (100 only once it ended)
                             {"log", log.size() > 6000 ? log.substr(log.size() - 6000) : log},
                             {"files", std::move(files)}};
    // The log may hold any bytes a scene's names brought: invalid UTF-8 is replaced, not fatal.
    res.set_content(doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
  }

  // A file of a finished build's output folder, and nothing outside it.
  void file(int id, const std::string& rel, httplib::Response& res) {
    fs::path dir;
    {
      const std::lock_guard lock(mu_);
      const auto it = jobs_.find(id);
      if (it == jobs_.end() || it->second.running) return error(res, 404, "no such file");
      dir = it->second.dir / "out";
    }
    std::error_code ec;
    const fs::path base = fs::canonical(dir, ec);
    const fs::path p = fs::weakly_canonical(dir / rel, ec);
    const auto [b, q] = std::mismatch(base.begin(), base.end(), p.begin(), p.end());
    if (ec || b != base.end() || !fs::is_regular_file(p, ec)) return error(res, 404, "no such file");
    const std::string ext = p.extension().string();
    const char* type = ext == ".html"  ? "text/html; charset=utf-8"
                       : ext == ".json" ? "application/json"
                       : ext == ".svg"  ? "image/svg+xml"
                       : ext == ".png"  ? "image/png"
                       : ext == ".3mf"  ? "model/3mf"
                                        : "application/octet-stream";
    res.set_content(read_file(p), type);
    if (ext == ".3mf" || ext == ".stl")
      res.set_header("Content-Disposition", fmt::format("attachment; filename=\"{}\"", p.filename().string()));
  }

  const ServeOptions& o_;
  fs::path root_;
  std::mutex mu_;
  std::map<int, Job> jobs_;
  int next_ = 1;
};

}  // namespace

int serve(const ServeOptions& options) {
  App app(options);
  return app.run();
}

}  // namespace mechfab
