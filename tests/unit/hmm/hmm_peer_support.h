// Helpers for the tests that compare against ../shared/peers (hmm_numpy.py, pomegranate):
// running a peer into a temporary work folder, reading its initial-model JSON, its
// headerless sequence CSVs and the log-likelihoods it prints.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avhmm/hmm/gmm_hmm.h"

namespace avhmm::test {

// "" when /usr/bin/python3 cannot import every module in `modules` (comma-separated).
bool python_has(const std::string& modules);

// A PEERS_WORK folder for this test process, made on first use and removed at exit.
std::string peers_work_dir();

// Runs `command` through /bin/sh; stdout into *output. Returns the exit status.
int run_command(const std::string& command, std::string* output);

// Makes $PEERS_WORK/data/hmm_<set> with make_data.sh unless present; its path, or "" on failure.
std::string peer_hmm_data(const std::string& set);

// hmm_common.py's initial-model JSON → GmmHmm (diag variances become diagonal matrices).
std::optional<GmmHmm> read_peer_model(const std::string& path);

// GmmHmm → the same JSON format (so that a peer can load a model we trained).
bool write_peer_model(const GmmHmm& model, const std::string& path);

// Headerless comma-separated numeric rows.
std::optional<Eigen::MatrixXd> read_peer_csv(const std::string& path);
// Every seq_*.csv of a folder, sorted by name.
std::vector<Eigen::MatrixXd> read_peer_sequences(const std::string& dir);

// Values following "LL=" on lines starting with `prefix` ("iter", "final", "epoch").
std::vector<double> parse_log_likelihoods(const std::string& log, const std::string& prefix);

}  // namespace avhmm::test
