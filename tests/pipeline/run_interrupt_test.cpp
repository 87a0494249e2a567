// `omnilivo run` stopped by SIGINT / SIGTERM halfway: the synthetic room sequence (20 s, long
// enough that the run takes a while) is written to a bag, the binary is started on it, and as
// soon as trajectory.tum holds a few poses the signal is sent. The run must exit with 128 +
// signal, and leave a trajectory.tum that parses and holds the frames processed (more than were
// seen when the signal went out, fewer than the whole sequence), a frames.csv that parses with
// one row per frame, and the map files. A run that stops on a read error halfway (a corrupt
// bz2 chunk) exits 1 naming the error and leaves the same valid partial outputs.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/csv.h"
#include "estimator/io/rosbag/bag_writer.h"
#include "estimator/io/tum.h"
#include "tests/pipeline/sequence_bag.h"
#include "tests/pipeline/synthetic_lio.h"
#include "tests/support/omnilivo_cli.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticLio;

const std::string kInterruptBinary = test_cli::omnilivoBinary();
using test_cli::readAll;

size_t countPoseLines(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) n += !line.empty() && line[0] != '#';
  return n;
}

class RunInterrupt : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string pattern = ::testing::TempDir() + "omnilivo_interrupt_XXXXXX";
    dir_ = new std::string(mkdtemp(pattern.data()));
    testing_lio::SyntheticLioOptions o;
    o.duration_s = 20.0;
    o.range_noise_m = 0.005;
    seq_ = new SyntheticLio(o);
    writeBag(*dir_ + "/seq.bag", BagWriterOptions{});
    BagWriterOptions bz2;
    bz2.compression = BagCompression::kBz2;
    bz2.chunk_threshold_bytes = 256 * 1024;
    writeBag(*dir_ + "/corrupt.bag", bz2);
    // Flip bytes in the middle of the file: inside a compressed chunk, whose bz2 CRC fails when
    // the reader gets there (the record structure, checked at open, stays intact).
    std::fstream f(*dir_ + "/corrupt.bag", std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const std::streamoff size = f.tellg();
    f.seekp(size / 2);
    const char garbage[64] = {'\x5a', '\x13', '\x77'};
    f.write(garbage, sizeof(garbage));
    ASSERT_TRUE(writeRigCalib(seq_->rig(), *dir_ + "/calib.yaml").ok());
    std::ofstream(*dir_ + "/preset.yaml") << "imu_init: {window_s: 0.5, min_samples: 50}\n";
  }
  static void writeBag(const std::string& path, const BagWriterOptions& options) {
    const Status bag = testing_lio::writeSequenceBag(seq_->stream(), seq_->rig(), path, options);
    ASSERT_TRUE(bag.ok()) << bag.error();
  }
  static void TearDownTestSuite() {
    delete seq_;
    delete dir_;
  }
  void SetUp() override {
    if (!std::ifstream(kInterruptBinary).good()) GTEST_SKIP() << kInterruptBinary << " not built";
  }

  /// Starts the run, sends `signal` once trajectory.tum has `poses_before_signal` poses, and
  /// returns the exit status (-1 if it did not exit normally); `poses_at_signal` gets the count.
  static int runAndSignal(const std::string& out, int signal, size_t poses_before_signal,
                          size_t* poses_at_signal) {
    const std::string log = out + ".log";
    const pid_t pid = fork();
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
      }
      execl(kInterruptBinary.c_str(), kInterruptBinary.c_str(), "run", (*dir_ + "/seq.bag").c_str(),
            "--calib", (*dir_ + "/calib.yaml").c_str(), "--config",
            (*dir_ + "/preset.yaml").c_str(), "--vision", "off", "-q", "-o", out.c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    *poses_at_signal = 0;
    int status = 0;
    for (;;) {
      if (waitpid(pid, &status, WNOHANG) == pid) {  // finished before the signal went out
        ADD_FAILURE() << "the run ended before it was signalled:\n" << readAll(log);
        return -1;
      }
      *poses_at_signal = countPoseLines(out + "/trajectory.tum");
      if (*poses_at_signal >= poses_before_signal) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(pid, signal);
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  static void expectValidPartialOutputs(const std::string& out, size_t poses_at_signal) {
    auto est = readTum(out + "/trajectory.tum");
    ASSERT_TRUE(est.ok()) << est.error();
    EXPECT_GE(est->size(), poses_at_signal);
    // The sequence has 200 scans; far fewer were processed.
    EXPECT_LT(est->size(), 150u) << "the run did not stop early";
    for (const StampedPose& p : *est) {
      EXPECT_LT((p.T_w_b.translation() - seq_->poseAt(p.t_ns).translation()).norm(), 0.1);
    }
    auto csv = readCsv(out + "/frames.csv");
    ASSERT_TRUE(csv.ok()) << csv.error();
    EXPECT_GE(csv->rows(), est->size());
    EXPECT_NE(readAll(out + "/map.pcd").find("DATA binary"), std::string::npos);
    EXPECT_EQ(readAll(out + "/map.ply").rfind("ply", 0), 0u);
  }

  static std::string* dir_;
  static SyntheticLio* seq_;
};
std::string* RunInterrupt::dir_ = nullptr;
SyntheticLio* RunInterrupt::seq_ = nullptr;

TEST_F(RunInterrupt, SigintLeavesValidOutputsAndExits130) {
  const std::string out = *dir_ + "/sigint";
  size_t poses_at_signal = 0;
  const int code = runAndSignal(out, SIGINT, 3, &poses_at_signal);
  const std::string log = readAll(out + ".log");
  EXPECT_EQ(code, 130) << log;
  EXPECT_NE(log.find("interrupted by SIGINT"), std::string::npos) << log;
  EXPECT_NE(log.find("summary"), std::string::npos) << log;
  expectValidPartialOutputs(out, poses_at_signal);
}

TEST_F(RunInterrupt, SigtermLeavesValidOutputsAndExits143) {
  const std::string out = *dir_ + "/sigterm";
  size_t poses_at_signal = 0;
  const int code = runAndSignal(out, SIGTERM, 3, &poses_at_signal);
  const std::string log = readAll(out + ".log");
  EXPECT_EQ(code, 143) << log;
  EXPECT_NE(log.find("interrupted by SIGTERM"), std::string::npos) << log;
  expectValidPartialOutputs(out, poses_at_signal);
}

TEST_F(RunInterrupt, ReadErrorHalfwayStopsWithValidPartialOutputs) {
  const std::string out = *dir_ + "/corrupt";
  const std::string cmd = "'" + kInterruptBinary + "' run '" + *dir_ + "/corrupt.bag' --calib '" +
                          *dir_ + "/calib.yaml' --config '" + *dir_ + "/preset.yaml' -q -o '" +
                          out + "' > '" + out + ".log' 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string log = readAll(out + ".log");
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 1) << log;
  EXPECT_NE(log.find("corrupt.bag"), std::string::npos) << log;
  EXPECT_NE(log.find("(run stopped)"), std::string::npos) << log;
  expectValidPartialOutputs(out, 3);
}

}  // namespace
}  // namespace omnilivo
