#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "focrt/telemetry/record_file.hpp"
#include "focrt/telemetry/tools.hpp"

namespace focrt::telemetry {
namespace {

namespace fs = std::filesystem;

struct Histogram {
  std::vector<double> lo_us, hi_us;  // bin edges
  std::vector<std::uint64_t> counts;
  double p50_us = 0.0, p99_us = 0.0, max_us = 0.0;
  double x_lo_us = 0.1, x_hi_us = 1.0;
  bool log_x = true;
  std::size_t n = 0;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

// Log-spaced bins (8 per decade) from just below the smallest to just above the largest value: latencies
// span microseconds to milliseconds, and a linear axis hides either the body or the tail. Values <= 0
// (clock granularity) count in the first bin. Data spanning less than a factor 20 gets linear bins.
Histogram histogram(const std::vector<double>& values_us) {
  Histogram h;
  h.n = values_us.size();
  if (values_us.empty()) return h;
  h.p50_us = percentile(values_us, 0.50);
  h.p99_us = percentile(values_us, 0.99);
  h.max_us = *std::max_element(values_us.begin(), values_us.end());
  double min_pos = h.max_us > 0.0 ? h.max_us : 1.0;
  for (double v : values_us) {
    if (v > 0.0) min_pos = std::min(min_pos, v);
  }
  h.log_x = h.max_us / min_pos > 20.0;
  if (!h.log_x) {
    // Less than ~1.3 decades: linear bins read better (a log axis would show a single tick label).
    constexpr int kBins = 40;
    const double lo = std::min(0.0, *std::min_element(values_us.begin(), values_us.end()));
    const double width = std::max(h.max_us - lo, 1e-3) / kBins;
    for (int i = 0; i < kBins; ++i) {
      h.lo_us.push_back(lo + i * width);
      h.hi_us.push_back(lo + (i + 1) * width);
    }
    h.counts.assign(kBins, 0);
    for (double v : values_us) {
      ++h.counts[static_cast<std::size_t>(std::clamp(static_cast<int>((v - lo) / width), 0, kBins - 1))];
    }
    h.x_lo_us = h.lo_us.front();
    h.x_hi_us = h.hi_us.back();
    return h;
  }
  constexpr double kPerDecade = 8.0;
  const double first = std::floor(std::log10(min_pos) * kPerDecade) / kPerDecade;
  const double last = std::ceil(std::log10(std::max(h.max_us, min_pos * 1.0001)) * kPerDecade) / kPerDecade;
  const int bins = std::max(1, static_cast<int>(std::lround((last - first) * kPerDecade)));
  for (int i = 0; i < bins; ++i) {
    h.lo_us.push_back(std::pow(10.0, first + i / kPerDecade));
    h.hi_us.push_back(std::pow(10.0, first + (i + 1) / kPerDecade));
  }
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  for (double v : values_us) {
    int b = 0;
    if (v > 0.0) b = static_cast<int>(std::floor((std::log10(v) - first) * kPerDecade));
    ++h.counts[static_cast<std::size_t>(std::clamp(b, 0, bins - 1))];
  }
  h.x_lo_us = h.lo_us.front();
  h.x_hi_us = h.hi_us.back();
  return h;
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string gp_string(const std::string& s) {  // a gnuplot double-quoted string
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string terminal(const PlotOptions& o, int w, int h) {
  std::ostringstream s;
  if (o.format == "svg") {
    s << "set terminal svg size " << w << "," << h
      << " dynamic noenhanced font 'Sans,11' background '#ffffff'\n";
  } else {
    s << "set terminal pngcairo size " << w << "," << h
      << " noenhanced font 'Sans,10' background '#ffffff'\n";
  }
  return s.str();
}

void grid_for(std::size_t n, int* rows, int* cols) {
  *cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  *rows = static_cast<int>((n + static_cast<std::size_t>(*cols) - 1) / static_cast<std::size_t>(*cols));
}

}  // namespace

int run_plot(const PlotOptions& opt, std::vector<std::string>* written) {
  std::string error;
  auto rec = read_recording(opt.path, &error);
  if (!rec) {
    std::fprintf(stderr, "focrt plot: %s\n", error.c_str());
    return 1;
  }
  if (opt.format != "png" && opt.format != "svg") {
    std::fprintf(stderr, "focrt plot: format must be png or svg, got '%s'\n", opt.format.c_str());
    return 2;
  }
  if (rec->motor_states.empty()) {
    std::fprintf(stderr, "focrt plot: %s holds no motor states: nothing to plot\n", opt.path.c_str());
    return 1;
  }
  std::string prefix = opt.output_prefix;
  if (prefix.empty()) {
    fs::path p(opt.path);
    prefix = (p.parent_path() / p.stem()).string();
  }
  char tmpl[] = "/tmp/focrt-plot-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) {
    std::fprintf(stderr, "focrt plot: cannot create a temporary directory\n");
    return 1;
  }
  const fs::path tmp(tmpl);

  std::int64_t t0 = rec->motor_states.front().sample_time_ns;
  for (const auto& r : rec->motor_states) t0 = std::min(t0, r.sample_time_ns);
  auto secs = [t0](std::int64_t t) { return static_cast<double>(t - t0) * 1e-9; };

  // Per-motor data files: measured (MS) and commanded (MC).
  std::map<std::uint32_t, std::string> joint_of;
  std::map<std::uint32_t, std::ofstream> ms_files, mc_files;
  for (const auto& r : rec->motor_states) {
    if (!ms_files.count(r.id)) {
      ms_files[r.id].open(tmp / ("ms_" + std::to_string(r.id) + ".dat"));
      joint_of[r.id] = r.joint_name;
    }
    ms_files[r.id] << secs(r.sample_time_ns) << ' ' << r.position_rad << ' ' << r.q_current_A << ' '
                   << r.d_current_A << ' ' << r.velocity_rad_s << '\n';
  }
  for (const auto& r : rec->motor_commands) {
    if (!joint_of.count(r.id)) continue;
    if (!mc_files.count(r.id)) mc_files[r.id].open(tmp / ("mc_" + std::to_string(r.id) + ".dat"));
    mc_files[r.id] << secs(r.publish_time_ns) << ' ' << r.position_rad << ' ' << r.q_current_A << '\n';
  }
  for (auto& [id, f] : ms_files) f.close();
  for (auto& [id, f] : mc_files) f.close();

  int rows = 1, cols = 1;
  grid_for(joint_of.size(), &rows, &cols);
  const std::string ext = opt.format;
  const std::string joints_out = prefix + "_joints." + ext;
  const std::string currents_out = prefix + "_currents." + ext;
  const std::string latency_out = prefix + "_latency." + ext;
  const std::string robot = rec->header.robot.empty() ? std::string("robot") : rec->header.robot;

  std::ostringstream gp;
  gp << "set datafile separator whitespace\nset grid\nset key top right font ',9'\n";
  auto panel_title = [&](std::uint32_t id) {
    const std::string& j = joint_of[id];
    return gp_string("motor " + std::to_string(id) + (j.empty() ? "" : " (" + j + ")"));
  };

  // 1. Joint tracking: measured vs commanded position per motor.
  gp << terminal(opt, 420 * cols, 300 * rows + 60) << "set output " << gp_string(joints_out) << "\n";
  gp << "set multiplot layout " << rows << "," << cols << " title "
     << gp_string("Position tracking — " + robot + " (measured vs vetted command)") << " font ',13'\n";
  gp << "set xlabel 'time [s]'\nset ylabel 'position [rad]'\n";
  for (const auto& [id, name] : joint_of) {
    gp << "set title " << panel_title(id) << "\n";
    gp << "plot " << gp_string((tmp / ("ms_" + std::to_string(id) + ".dat")).string())
       << " using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'measured'";
    if (mc_files.count(id)) {
      gp << ", " << gp_string((tmp / ("mc_" + std::to_string(id) + ".dat")).string())
         << " using 1:2 with lines lw 1.5 dt 2 lc rgb '#d62728' title 'commanded'";
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";

  // 2. Currents: measured q and d current per motor.
  gp << terminal(opt, 420 * cols, 300 * rows + 60) << "set output " << gp_string(currents_out) << "\n";
  gp << "set multiplot layout " << rows << "," << cols << " title " << gp_string("Motor currents — " + robot)
     << " font ',13'\n";
  gp << "set xlabel 'time [s]'\nset ylabel 'current [A]'\n";
  for (const auto& [id, name] : joint_of) {
    const std::string f = gp_string((tmp / ("ms_" + std::to_string(id) + ".dat")).string());
    gp << "set title " << panel_title(id) << "\n";
    gp << "plot " << f << " using 1:3 with lines lw 2 lc rgb '#2ca02c' title 'iq (torque-producing)', " << f
       << " using 1:4 with lines lw 1.5 lc rgb '#9467bd' title 'id'\n";
  }
  gp << "unset multiplot\n";

  // 3. Latency histograms, from the timestamps every sample carries.
  std::vector<double> dds_us, bridge_us, e2e_us;
  std::set<std::uint64_t> seen;
  for (const auto& r : rec->motor_states) {
    if (!seen.insert(r.seq).second) continue;  // one value per sample, not per motor
    dds_us.push_back(static_cast<double>(r.recv_ns - r.dds_publish_time_ns) * 1e-3);
    bridge_us.push_back(static_cast<double>(r.dds_publish_time_ns - r.publish_time_ns) * 1e-3);
  }
  seen.clear();
  for (const auto& r : rec->motor_commands) {
    if (!seen.insert(r.seq).second) continue;
    e2e_us.push_back(static_cast<double>(r.publish_time_ns - r.source_sample_time_ns) * 1e-3);
  }
  struct Panel {
    std::string title;
    Histogram h;
    std::string file;
  };
  std::vector<Panel> panels;
  panels.push_back({"DDS publish → recorder receive (motor_states)", histogram(dds_us), "h_dds.dat"});
  panels.push_back({"shared-memory publish → DDS publish (bridge)", histogram(bridge_us), "h_bridge.dat"});
  if (!e2e_us.empty()) {
    panels.push_back({"states sampled → vetted command published", histogram(e2e_us), "h_e2e.dat"});
  }
  gp << terminal(opt, 1400, 380 * static_cast<int>(panels.size()) + 60) << "set output "
     << gp_string(latency_out) << "\n";
  gp << "set multiplot layout " << panels.size() << ",1 title " << gp_string("Latency — " + robot)
     << " font ',13'\n";
  gp << "set ylabel 'samples'\n";
  gp << "set style fill solid 0.6 border -1\nset key off\n";
  for (auto& p : panels) {
    std::ofstream f(tmp / p.file);
    for (std::size_t i = 0; i < p.h.counts.size(); ++i) {
      const double c = static_cast<double>(p.h.counts[i]);
      f << std::sqrt(p.h.lo_us[i] * p.h.hi_us[i]) << ' ' << c << ' ' << p.h.lo_us[i] << ' ' << p.h.hi_us[i]
        << " 0 " << c << '\n';
    }
    f.close();
    char stats[200];
    std::snprintf(stats, sizeof stats, "  (n = %zu, p50 %.1f us, p99 %.1f us, max %.1f us)", p.h.n,
                  p.h.p50_us, p.h.p99_us, p.h.max_us);
    gp << "set title " << gp_string(p.title + stats) << "\n";
    if (p.h.log_x) {
      gp << "set logscale x\nset xlabel 'latency [us] (log scale)'\n";
    } else {
      gp << "unset logscale x\nset xlabel 'latency [us]'\n";
    }
    if (p.h.n == 0) {
      gp << "unset logscale x\nset label 1 'no samples' at graph 0.5, graph 0.5 center\n"
         << "plot [0:1] [0:1] NaN notitle\nunset label 1\n";
    } else {
      gp << "set xrange [" << p.h.x_lo_us << ":" << p.h.x_hi_us << "]\nset yrange [0:*]\n";
      gp << "plot " << gp_string((tmp / p.file).string())
         << " using 1:2:3:4:5:6 with boxxyerrorbars lc rgb '#ff7f0e' fs solid 0.6 border lc rgb '#000000'\n";
    }
  }
  gp << "unset multiplot\nunset logscale x\nset autoscale x\n";

  const fs::path script = tmp / "plot.gp";
  {
    std::ofstream s(script);
    s << gp.str();
  }
  // gnuplot's warnings (e.g. "empty y range" for a motor that held still) go to a log shown only on failure.
  const fs::path gp_log = tmp / "gnuplot.log";
  const std::string cmd =
      quote(opt.gnuplot) + " " + quote(script.string()) + " >" + quote(gp_log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::ifstream l(gp_log);
    std::stringstream text;
    text << l.rdbuf();
    std::fprintf(stderr, "%s", text.str().c_str());
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (rc != 0) {
    std::fprintf(stderr,
                 "focrt plot: gnuplot failed (status %d); is gnuplot (Debian gnuplot-nox) installed?\n", rc);
    return 1;
  }
  for (const auto& out : {joints_out, currents_out, latency_out}) {
    std::fprintf(opt.log, "focrt plot: wrote %s\n", out.c_str());
    if (written) written->push_back(out);
  }
  return 0;
}

}  // namespace focrt::telemetry
