#include "sweep.hpp"

#include "csv.hpp"
#include "name_list.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace ascari {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

SweepKey parse_sweep_key(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument("--set: expected KEY=v1,v2,..., got '" + text + "'");
  SweepKey key{text.substr(0, eq), split_list(std::string_view(text).substr(eq + 1), ',')};
  if (key.path.starts_with("WORLD.")) key.path = key.path.substr(6);
  if (key.values.empty()) throw std::invalid_argument("--set " + key.path + ": no values");
  return key;
}

SweepPlot parse_sweep_plot(const std::string& text) {
  std::vector<std::string> parts;
  for (std::size_t from = 0;;) {
    const std::size_t colon = text.find(':', from);
    parts.push_back(text.substr(from, colon - from));
    if (colon == std::string::npos) break;
    from = colon + 1;
  }
  if (parts.size() < 2 || parts.size() > 3 || std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    throw std::invalid_argument("--plot: expected METRIC:KEY or METRIC:KEY:BY (e.g. messages_dropped:COMMUNICATION.1.probability:RANGE), got '" +
                                text + "'");
  for (std::size_t k = 1; k < parts.size(); ++k)
    if (parts[k].starts_with("WORLD.")) parts[k] = parts[k].substr(6);
  return {parts[0], parts[1], parts.size() == 3 ? parts[2] : std::string()};
}

namespace {

// The node at `path` below `world` (maps by key, lists by index); the last key of a map may be
// new. Throws naming the part of the path that is not there.
YAML::Node node_at(YAML::Node world, const std::string& path) {
  const std::vector<std::string> parts = split_list(path, '.');
  YAML::Node node = world;
  std::string where = "WORLD";
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const std::string& part = parts[k];
    const bool last = k + 1 == parts.size();
    if (node.IsSequence()) {
      char* end = nullptr;
      const unsigned long index = std::strtoul(part.c_str(), &end, 10);
      if (*end != '\0' || index >= node.size())
        throw std::runtime_error("--set " + path + ": " + where + " is a list of " + std::to_string(node.size()) +
                                 " items, '" + part + "' is not one of its indices");
      node.reset(node[index]);
    } else if (node.IsMap()) {
      if (!node[part] && !last) {
        std::string keys;
        for (const auto& kv : node) keys += (keys.empty() ? "" : ", ") + kv.first.as<std::string>();
        throw std::runtime_error("--set " + path + ": " + where + " has no key '" + part + "' (it has: " + keys + ")");
      }
      node.reset(node[part]);
    } else {
      throw std::runtime_error("--set " + path + ": " + where + " is a single value, not a map or a list");
    }
    where += "." + part;
  }
  return node;
}

struct Run {
  std::size_t index = 0;
  std::vector<std::string> values;  // per key
  unsigned seed = 1;
  fs::path dir;
  std::string status;  // "ok", or why it failed
  nlohmann::json stats;
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  const std::size_t nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

std::vector<std::string> server_command(const SweepOptions& o, const Run& run) {
  std::vector<std::string> args = {o.server.string(),      (run.dir / "config.yaml").string(), "--seed", std::to_string(run.seed),
                                   "--quiet",              "--stats", (run.dir / "stats.json").string()};
  args.insert(args.end(), o.server_flags.begin(), o.server_flags.end());
  return args;
}

// The run's config is written elsewhere: its plugins are still found next to the original.
std::string plugin_path(const SweepOptions& o) {
  const char* old_path = std::getenv("ASCARI_PLUGIN_PATH");
  return fs::absolute(o.config).parent_path().string() + (old_path ? std::string(":") + old_path : "");
}

std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// A line of sh that does what start_server() does, status file included, on any machine that
// sees the same paths.
std::string shell_command(const SweepOptions& o, const Run& run) {
  std::string line = "ASCARI_PLUGIN_PATH=" + shell_quoted(plugin_path(o));
  for (const std::string& a : server_command(o, run)) line += " " + shell_quoted(a);
  const std::string status = shell_quoted((run.dir / "status").string());
  line += " > " + shell_quoted((run.dir / "log.txt").string()) + " 2>&1; s=$?; if [ $s -eq 0 ]; then echo ok; else echo \"failed: exit status $s\"; fi > " + status;
  return line;
}

pid_t start_server(const SweepOptions& o, const Run& run) {
  std::vector<std::string> args = server_command(o, run);
  const std::string log = (run.dir / "log.txt").string();
  const std::string plugins = plugin_path(o);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start a run: fork failed");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    setenv("ASCARI_PLUGIN_PATH", plugins.c_str(), 1);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

std::string outcome(int status, const Run& run) {
  const std::string log = last_line(read_text(run.dir / "log.txt"));
  if (WIFSIGNALED(status)) return "failed: killed by signal " + std::to_string(WTERMSIG(status)) + (log.empty() ? "" : ": " + log);
  const int code = WEXITSTATUS(status);
  if (code == 127 && log.empty()) return "failed: cannot run the server";
  if (code != 0) return "failed: exit status " + std::to_string(code) + (log.empty() ? "" : ": " + log);
  return "ok";
}

// The numbers of a stats JSON, nested objects flattened as "object.key" (lists and the
// per-agent tables left out: one row per run; every metric kept, however many).
void flatten(const nlohmann::json& j, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string name = prefix + it.key();
    if (it->is_number() || it->is_boolean()) {
      out.emplace_back(name, it->dump());
    } else if (it->is_object() && (it->size() <= 32 || name == "metrics")) {
      flatten(*it, name + ".", out);
    }
  }
}

std::string eta(double seconds) {
  const auto s = static_cast<long long>(std::llround(seconds));
  return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
}

fs::path plot(const SweepOptions& o, const SweepPlot& p, const std::vector<std::string>& columns, const std::vector<std::vector<std::string>>& rows) {
  const auto column = [&](const std::string& name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end()) throw std::runtime_error("--plot " + p.metric + ":" + p.key + ": no column '" + name + "' in results.csv");
    return static_cast<std::size_t>(it - columns.begin());
  };
  const std::size_t x = column(p.key), y = column(p.metric), status = column("status");
  const auto swept = [&](const std::string& key) {
    for (const SweepKey& k : o.keys)
      if (k.path == key) return k.values;
    throw std::runtime_error("--plot " + p.metric + ":" + p.key + (p.by.empty() ? "" : ":" + p.by) + ": '" + key + "' is not a swept key");
  };
  const std::vector<std::string> order = swept(p.key);  // the key's values, as swept
  // One series, or one per value of `by`.
  const std::vector<std::string> series = p.by.empty() ? std::vector<std::string>{""} : swept(p.by);
  const std::size_t group = p.by.empty() ? 0 : column(p.by);
  std::map<std::pair<std::string, std::string>, std::vector<double>> samples;  // (series, x) -> values
  for (const auto& row : rows)
    if (row[status] == "ok" && !row[y].empty()) samples[{p.by.empty() ? "" : row[group], row[x]}].push_back(std::stod(row[y]));
  const std::string stem = "plot-" + p.metric + "-vs-" + p.key + (p.by.empty() ? "" : "-by-" + p.by);
  std::string data;
  for (const std::string& s : series) {
    data += fmt::format("# {}\n", p.by.empty() ? p.metric : p.by + " = " + s);
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::vector<double>& v = samples[{s, order[k]}];
      if (v.empty()) continue;
      double mean = 0, var = 0;
      for (double sample : v) mean += sample / static_cast<double>(v.size());
      for (double sample : v) var += (sample - mean) * (sample - mean) / std::max<double>(1, static_cast<double>(v.size()) - 1);
      const double ci = v.size() > 1 ? 1.96 * std::sqrt(var / static_cast<double>(v.size())) : 0.0;
      data += fmt::format("{} \"{}\" {} {} {}\n", k, order[k], mean, ci, v.size());
    }
    data += "\n\n";  // gnuplot: the next index
  }
  write_text(o.out / (stem + ".dat"), data);
  std::string titles;
  for (const std::string& s : series) titles += (titles.empty() ? "" : " ") + fmt::format("\"{}\"", p.by + " = " + s);
  // Series side by side at each x, a little apart, so that their bars do not hide each other.
  const std::string plot_line =
      p.by.empty() ? fmt::format(R"("{0}" using 1:3:4:xtic(2) with yerrorbars pt 7 lc rgb "#1f77b4", "" using 1:3 with lines lc rgb "#1f77b4")",
                                 (o.out / (stem + ".dat")).string())
                   : fmt::format(R"("{0}" index 0 using 1:(NaN):xtic(2) notitle, )"
                                 R"(for [i=0:{1}] "{0}" index i using ($1 + (i - {1}/2.0) * 0.04):3:4 with yerrorbars pt 7 lc i+1 notitle, )"
                                 R"(for [i=0:{1}] "{0}" index i using ($1 + (i - {1}/2.0) * 0.04):3 with lines lc i+1 title word(titles, i+1))",
                                 (o.out / (stem + ".dat")).string(), series.size() - 1);
  const std::string script = fmt::format(R"gp(set datafile separator whitespace
set title "{0} against {1} (mean, 95% confidence)" noenhanced
set xlabel "{1}" noenhanced
set ylabel "{0}" noenhanced
set grid
set key {4} noenhanced
set offsets 0.3, 0.3, 0, 0
titles = '{5}'
plots = "png svg"
do for [t in plots] {{
  if (t eq "png") {{ set terminal pngcairo size 800,500 }} else {{ set terminal svg size 800,500 }}
  set output "{2}." . t
  plot {3}
}}
)gp",
                                         p.metric, p.key, (o.out / stem).string(), plot_line, p.by.empty() ? "off" : "below horizontal",
                                         titles);
  const fs::path gp = o.out / (stem + ".gp");
  write_text(gp, script);
  const std::string command = "gnuplot " + gp.string() + " > " + (o.out / (stem + ".log")).string() + " 2>&1";
  if (std::system(command.c_str()) != 0)
    throw std::runtime_error("gnuplot failed on " + gp.string() + " (is gnuplot installed? Debian: gnuplot-nox): " +
                             last_line(read_text(o.out / (stem + ".log"))));
  return o.out / (stem + ".png");
}

}  // namespace

SweepSummary run_sweep(const SweepOptions& o, const std::function<void(const std::string&)>& progress) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(o.config.string());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(o.config.string() + ": " + e.what());
  }
  // The nested form has everything under WORLD, the flat form at the top.
  const bool nested = root.IsMap() && root["WORLD"];
  for (const SweepKey& k : o.keys) node_at(YAML::Clone(nested ? root["WORLD"] : root), k.path);
  fs::create_directories(o.out / "runs");

  // The cross product, the first key varying slowest, then the seeds.
  std::vector<Run> runs;
  std::vector<std::size_t> digit(o.keys.size(), 0);
  for (;;) {
    for (unsigned seed = 1; seed <= o.seeds; ++seed) {
      Run r;
      r.index = runs.size();
      r.seed = seed;
      for (std::size_t k = 0; k < o.keys.size(); ++k) r.values.push_back(o.keys[k].values[digit[k]]);
      r.dir = fs::absolute(o.out) / "runs" / fmt::format("{:04}", r.index);  // absolute: the emitted commands run anywhere
      runs.push_back(std::move(r));
    }
    std::size_t k = o.keys.size();
    while (k > 0 && ++digit[k - 1] == o.keys[k - 1].values.size()) digit[--k] = 0;
    if (k == 0) break;
  }

  SweepSummary summary;
  summary.runs = runs.size();
  std::vector<Run*> pending;
  for (Run& r : runs) {
    YAML::Node variant = YAML::Clone(root);
    for (std::size_t k = 0; k < o.keys.size(); ++k) node_at(nested ? variant["WORLD"] : variant, o.keys[k].path) = r.values[k];
    YAML::Emitter emitter;
    emitter << variant;
    const std::string text = std::string(emitter.c_str()) + "\n";
    fs::create_directories(r.dir);
    // Done before with this very config and seed: not run again.
    const bool done = fs::exists(r.dir / "status") && read_text(r.dir / "status") == "ok\n" &&
                      fs::exists(r.dir / "config.yaml") && read_text(r.dir / "config.yaml") == text &&
                      read_text(r.dir / "seed") == std::to_string(r.seed) + "\n";
    if (done) {
      r.status = "ok";
      ++summary.skipped;
      continue;
    }
    if (o.collect_only) {  // a failure recorded for this very run stands; anything else was not run
      const bool same = read_text(r.dir / "config.yaml") == text && read_text(r.dir / "seed") == std::to_string(r.seed) + "\n";
      r.status = same && fs::exists(r.dir / "status") ? last_line(read_text(r.dir / "status")) : "failed: not run";
      if (r.status.rfind("failed: ", 0) != 0) r.status = "failed: " + r.status;
      ++summary.failed;
      continue;
    }
    write_text(r.dir / "config.yaml", text);
    write_text(r.dir / "seed", std::to_string(r.seed) + "\n");
    fs::remove(r.dir / "status");
    fs::remove(r.dir / "stats.json");
    pending.push_back(&r);
  }

  if (!o.emit_commands.empty()) {
    std::string lines;
    for (const Run* r : pending) lines += shell_command(o, *r) + "\n";
    write_text(o.emit_commands, lines);
    summary.emitted = pending.size();
    return summary;
  }

  const Clock::time_point start = Clock::now();
  std::map<pid_t, std::pair<Run*, Clock::time_point>> active;
  std::size_t next = 0, finished = 0;
  auto report = [&] {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    const std::size_t total = pending.size();
    const double left = finished > 0 ? elapsed / static_cast<double>(finished) * static_cast<double>(total - finished) : 0;
    const int width = 30;
    const int filled = total ? static_cast<int>(width * finished / total) : width;
    progress(fmt::format("\r[{}{}] {}/{} runs, {} failed, {} skipped{}", std::string(filled, '#'), std::string(width - filled, ' '),
                         finished, total, summary.failed, summary.skipped, finished > 0 && finished < total ? ", ETA " + eta(left) : ""));
  };
  report();
  while (finished < pending.size()) {
    while (active.size() < std::max(1u, o.jobs) && next < pending.size()) {
      Run* r = pending[next++];
      active.emplace(start_server(o, *r), std::pair{r, Clock::now()});
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0 && active.count(pid)) {
      Run& r = *active[pid].first;
      r.status = active[pid].second + o.timeout < Clock::now() ? "failed: timed out after " + std::to_string(o.timeout.count()) + " s"
                                                               : outcome(status, r);
      write_text(r.dir / "status", r.status + "\n");
      active.erase(pid);
      ++finished;
      if (r.status != "ok") ++summary.failed;
      report();
      continue;
    }
    for (const auto& [running, what] : active)
      if (what.second + o.timeout < Clock::now()) kill(running, SIGKILL);  // reaped, and reported, above
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  progress("\n");
  summary.done = finished;

  // One row per run: its keys, seed and outcome, then every number of its stats.
  std::vector<std::string> columns = {"run"};
  for (const SweepKey& k : o.keys) columns.push_back(k.path);
  for (const char* c : {"seed", "status", "error"}) columns.push_back(c);
  const std::size_t fixed = columns.size();
  std::vector<std::vector<std::pair<std::string, std::string>>> numbers(runs.size());
  for (Run& r : runs) {
    if (r.status.empty()) r.status = read_text(r.dir / "status").empty() ? "failed: no status" : last_line(read_text(r.dir / "status"));
    if (r.status != "ok" || !fs::exists(r.dir / "stats.json")) continue;
    try {
      flatten(nlohmann::json::parse(read_text(r.dir / "stats.json")), "", numbers[r.index]);
    } catch (const nlohmann::json::exception& e) {
      r.status = std::string("failed: stats.json does not parse: ") + e.what();
      continue;
    }
    for (const auto& [name, value] : numbers[r.index])
      if (std::find(columns.begin() + static_cast<std::ptrdiff_t>(fixed), columns.end(), name) == columns.end()) columns.push_back(name);
  }
  std::vector<std::vector<std::string>> rows;
  std::string csv;
  for (std::size_t c = 0; c < columns.size(); ++c) csv += (c ? "," : "") + csv_field(columns[c]);
  csv += "\n";
  for (const Run& r : runs) {
    std::vector<std::string>& row = rows.emplace_back(columns.size());
    row[0] = std::to_string(r.index);
    for (std::size_t k = 0; k < o.keys.size(); ++k) row[1 + k] = r.values[k];
    row[1 + o.keys.size()] = std::to_string(r.seed);
    const bool ok = r.status == "ok";
    row[2 + o.keys.size()] = ok ? "ok" : "failed";
    row[3 + o.keys.size()] = ok ? "" : r.status.substr(std::string("failed: ").size());
    for (const auto& [name, value] : numbers[r.index])
      row[static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin())] = value;
    for (std::size_t c = 0; c < row.size(); ++c) csv += (c ? "," : "") + csv_field(row[c]);
    csv += "\n";
  }
  summary.csv = o.out / "results.csv";
  write_text(summary.csv, csv);
  for (const SweepPlot& p : o.plots) summary.plots.push_back(plot(o, p, columns, rows));
  return summary;
}

}  // namespace ascari
