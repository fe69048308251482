#include "hmm_peer_support.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace avhmm::test {
namespace fs = std::filesystem;

bool python_has(const std::string& modules) {
  if (!fs::exists("/usr/bin/python3")) return false;
  std::string out;
  return run_command("/usr/bin/python3 -c 'import " + modules + "' 2>/dev/null", &out) == 0;
}

std::string peers_work_dir() {
  static const std::string dir = [] {
    const fs::path p = fs::temp_directory_path() / ("avhmm-hmm-tests-" + std::to_string(getpid()));
    fs::create_directories(p);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("avhmm-hmm-tests-" + std::to_string(getpid())), ec);
    });
    return p.string();
  }();
  return dir;
}

int run_command(const std::string& command, std::string* output) {
  output->clear();
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) output->append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string peer_hmm_data(const std::string& set) {
  const std::string dir = peers_work_dir() + "/data/hmm_" + set;
  if (fs::exists(dir + "/seq_000.csv")) return dir;
  std::string out;
  const std::string cmd = "PEERS_WORK=" + peers_work_dir() + " " + shared_dir() +
                          "/peers/make_data.sh " + set + " 2>&1";
  if (run_command(cmd, &out) != 0 || !fs::exists(dir + "/seq_000.csv")) {
    ADD_FAILURE() << "make_data.sh " << set << " failed:\n" << out;
    return "";
  }
  return dir;
}

std::optional<GmmHmm> read_peer_model(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  const int N = j["N"], M = j["M"], D = j["D"];
  GmmHmm m;
  m.covariance_type = j["cov_type"] == "full" ? CovarianceType::kFull : CovarianceType::kDiagonal;
  m.initial.resize(N);
  m.transition.resize(N, N);
  m.weights.resize(N, M);
  m.means.resize(N * M, D);
  for (int a = 0; a < N; ++a) {
    m.initial[a] = j["start"][a];
    for (int b = 0; b < N; ++b) m.transition(a, b) = j["trans"][a][b];
    const auto& state = j["states"][a];
    for (int c = 0; c < M; ++c) {
      m.weights(a, c) = state["weights"][c];
      Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(D, D);
      for (int d = 0; d < D; ++d) {
        m.means(a * M + c, d) = state["means"][c][d];
        if (m.covariance_type == CovarianceType::kFull) {
          for (int e = 0; e < D; ++e) cov(d, e) = state["covs"][c][d][e];
        } else {
          cov(d, d) = state["covs"][c][d];
        }
      }
      m.covariances.push_back(cov);
    }
  }
  return m;
}

bool write_peer_model(const GmmHmm& model, const std::string& path) {
  const int N = model.num_states(), M = model.num_mixtures(), D = model.dim();
  const bool full = model.covariance_type == CovarianceType::kFull;
  nlohmann::json j;
  j["N"] = N;
  j["M"] = M;
  j["D"] = D;
  j["cov_type"] = full ? "full" : "diag";
  for (int a = 0; a < N; ++a) {
    j["start"].push_back(model.initial[a]);
    nlohmann::json row = nlohmann::json::array();
    for (int b = 0; b < N; ++b) row.push_back(model.transition(a, b));
    j["trans"].push_back(row);
    nlohmann::json state;
    for (int c = 0; c < M; ++c) {
      const int k = model.component(a, c);
      state["weights"].push_back(model.weights(a, c));
      nlohmann::json mean = nlohmann::json::array(), cov = nlohmann::json::array();
      for (int d = 0; d < D; ++d) {
        mean.push_back(model.means(k, d));
        if (full) {
          nlohmann::json r = nlohmann::json::array();
          for (int e = 0; e < D; ++e) r.push_back(model.covariances[k](d, e));
          cov.push_back(r);
        } else {
          cov.push_back(model.covariances[k](d, d));
        }
      }
      state["means"].push_back(mean);
      state["covs"].push_back(cov);
    }
    j["states"].push_back(state);
  }
  std::ofstream out(path);
  out << j.dump();  // nlohmann writes doubles with round-trip precision
  return static_cast<bool>(out);
}

std::optional<Eigen::MatrixXd> read_peer_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    const char* p = line.c_str();
    char* end;
    while (*p) {
      row.push_back(std::strtod(p, &end));
      if (end == p) return std::nullopt;
      p = end;
      if (*p == ',') ++p;
    }
    if (!rows.empty() && row.size() != rows[0].size()) return std::nullopt;
    rows.push_back(std::move(row));
  }
  if (rows.empty()) return std::nullopt;
  Eigen::MatrixXd X(rows.size(), rows[0].size());
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < rows[r].size(); ++c) X(r, c) = rows[r][c];
  return X;
}

std::vector<Eigen::MatrixXd> read_peer_sequences(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("seq_", 0) == 0 && e.path().extension() == ".csv") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<Eigen::MatrixXd> out;
  for (const auto& f : files)
    if (auto X = read_peer_csv(f)) out.push_back(*X);
  return out;
}

std::vector<double> parse_log_likelihoods(const std::string& log, const std::string& prefix) {
  std::vector<double> out;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) != 0) continue;
    const auto pos = line.find("LL=");
    if (pos != std::string::npos) out.push_back(std::strtod(line.c_str() + pos + 3, nullptr));
  }
  return out;
}

}  // namespace avhmm::test
