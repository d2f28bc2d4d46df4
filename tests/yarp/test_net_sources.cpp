// open_source("yarp:/PORT") as the rest of the project uses it (the recorded 320x240 image message
// replayed by a camera port), the yarp_* options, and where the name server's address comes from.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "icv/hw/source.hpp"
#include "icv/hw/yarp/name_server.hpp"
#include "icv/hw/yarp/port.hpp"
#include "yarp_peer.hpp"

namespace {

namespace y = icv::hw::yarp;
using yarp_test::Bytes;
using yarp_test::FakeNameServer;
using Kind = icv::hw::ReadResult::Kind;
using namespace std::chrono_literals;

TEST(YarpSource, OpenSourceReadsALiveCameraPort) {
  const yarp_test::Watchdog watchdog;
  const auto dir = icv_test::dataset_path(yarp_test::kWireSample);
  if (dir.empty()) GTEST_SKIP() << "dataset ../shared/datasets/yarp-wire-sample is absent";
  const Bytes recorded = yarp_test::read_bytes(dir / "image-msg-320x240-rgb.bin");
  FakeNameServer ns;
  y::PortOptions camera_options;
  camera_options.name = "/icub/cam/left";
  camera_options.server = {"127.0.0.1", ns.port()};
  y::Port camera(camera_options);
  icv::hw::SourceOptions so;
  so.yarp_server = ns.address();
  auto source = icv::hw::open_source("yarp:/icub/cam/left", so);
  EXPECT_EQ(source->info().kind, "yarp");
  EXPECT_TRUE(source->info().live);
  EXPECT_GT(ns.port_of("/icv/icub/cam/left:i"), 0);
  ASSERT_TRUE(yarp_test::eventually([&] { return camera.output_count() == 1; }));
  camera.write(recorded);  // the bytes YARP's camera sent, as they were
  const auto r = source->next();
  ASSERT_EQ(r.kind, Kind::Frame) << r.reason;
  ASSERT_EQ(r.frame.image.size(), cv::Size(320, 240));
  ASSERT_EQ(r.frame.image.type(), CV_8UC3);
  // The pixels, straight from the recorded bytes: index 34, command + envelope, header 60.
  const std::size_t pixels = 34 + yarp_test::le32u(recorded.data() + 18) + 60;
  for (const cv::Point p :
       {cv::Point(0, 0), cv::Point(319, 0), cv::Point(160, 120), cv::Point(319, 239), cv::Point(7, 201)}) {
    const std::uint8_t* rgb =
        recorded.data() + pixels + 3 * (static_cast<std::size_t>(p.y) * 320 + static_cast<std::size_t>(p.x));
    EXPECT_EQ(r.frame.image.at<cv::Vec3b>(p), cv::Vec3b(rgb[2], rgb[1], rgb[0])) << p;
  }
  EXPECT_GE(r.frame.sequence, 0);
  EXPECT_GT(r.frame.timestamp, 1.7e9);  // the sender's epoch stamp
}

TEST(YarpSource, BadSpecsAndOptionsAreSourceErrors) {
  const yarp_test::Watchdog watchdog;
  icv::hw::SourceOptions so;
  so.yarp_server = "127.0.0.1:1";
  for (const std::string spec : {"yarp:", "yarp:icub/cam", "yarp:/"}) {
    try {
      icv::hw::open_source(spec, so);
      ADD_FAILURE() << spec << " opened";
    } catch (const icv::hw::SourceError& e) {
      EXPECT_NE(std::string(e.what()).find("yarp:/PORT"), std::string::npos) << e.what();
    }
  }
  so.yarp_connect = "sideways";
  EXPECT_THROW(icv::hw::open_source("yarp:/icub/cam/left", so), icv::hw::SourceError);
  so.yarp_connect = "add";
  so.yarp_version = 5;
  EXPECT_THROW(icv::hw::open_source("yarp:/icub/cam/left", so), icv::hw::SourceError);
  so.yarp_version = 3;
  so.yarp_server = "localhost";  // no port
  EXPECT_THROW(icv::hw::open_source("yarp:/icub/cam/left", so), icv::hw::SourceError);
}

// Sets (or unsets, for nullptr) an environment variable for the scope.
class EnvVar {
 public:
  EnvVar(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    had_ = std::getenv(name) != nullptr;
    if (value) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~EnvVar() {
    if (had_) {
      ::setenv(name_, old_.c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }
  EnvVar(const EnvVar&) = delete;
  EnvVar& operator=(const EnvVar&) = delete;

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

class TempFolder {
 public:
  TempFolder()
      : path_(std::filesystem::temp_directory_path() / ("icv_yarp_conf_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempFolder() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  void write(const std::filesystem::path& relative, const std::string& text) const {
    std::filesystem::create_directories((path_ / relative).parent_path());
    std::ofstream(path_ / relative) << text;
  }

 private:
  std::filesystem::path path_;
};

TEST(YarpNameServerAddress, FromTheOverrideYarpConfigHomeXdgHomeOrTheDefault) {
  const yarp_test::Watchdog watchdog;
  TempFolder t;
  t.write("conf/yarp.conf", "192.168.100.10 10123 yarp\n");
  t.write("xdg/yarp/yarp.conf", "10.0.0.2 10000\n");
  t.write("home/.config/yarp/yarp.conf", "\n  10.0.0.3 10001 yarp\n");
  {
    EnvVar a("YARP_CONFIG_HOME", (t.path() / "conf").c_str());
    EnvVar b("XDG_CONFIG_HOME", (t.path() / "xdg").c_str());
    const auto found = y::find_name_server();
    EXPECT_EQ(found.address, (y::Endpoint{"192.168.100.10", 10123}));
    EXPECT_EQ(found.origin, (t.path() / "conf" / "yarp.conf").string());
    EXPECT_EQ(y::find_name_server("icubsrv:10000").address, (y::Endpoint{"icubsrv", 10000}));
    EXPECT_EQ(y::find_name_server("[::1]:10002").address, (y::Endpoint{"::1", 10002}));
    EXPECT_EQ(y::find_name_server("icubsrv:10000").origin, "override");
  }
  {
    EnvVar a("YARP_CONFIG_HOME", nullptr);
    EnvVar b("XDG_CONFIG_HOME", (t.path() / "xdg").c_str());
    EXPECT_EQ(y::find_name_server().address, (y::Endpoint{"10.0.0.2", 10000}));
  }
  {
    EnvVar a("YARP_CONFIG_HOME", nullptr);
    EnvVar b("XDG_CONFIG_HOME", nullptr);
    EnvVar c("HOME", (t.path() / "home").c_str());
    EXPECT_EQ(y::yarp_config_home(), t.path() / "home" / ".config" / "yarp");
    EXPECT_EQ(y::find_name_server().address, (y::Endpoint{"10.0.0.3", 10001}));
  }
  {
    EnvVar a("YARP_CONFIG_HOME", (t.path() / "nothing-here").c_str());
    const auto found = y::find_name_server();
    EXPECT_EQ(found.address, (y::Endpoint{"127.0.0.1", 10000}));
    EXPECT_EQ(found.origin, "default");
  }
}

TEST(YarpNameServerAddress, MalformedAddressesAreErrorsNamingThem) {
  const yarp_test::Watchdog watchdog;
  for (const char* bad : {"localhost", ":10000", "host:", "host:0", "host:65536", "host:12x", "[::1]10000"}) {
    EXPECT_THROW(y::find_name_server(bad), std::invalid_argument) << bad;
  }
  TempFolder t;
  t.write("a/yarp.conf", "icubsrv ten yarp\n");
  t.write("b/yarp.conf", "10.0.0.1 10000 ros\n");
  t.write("c/yarp.conf", "\n\n");
  for (const char* sub : {"a", "b", "c"}) {
    const auto file = t.path() / sub / "yarp.conf";
    try {
      y::read_yarp_conf(file);
      ADD_FAILURE() << file << " was read";
    } catch (const y::NetworkError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(file.string() + ": ", 0), 0u) << e.what();
    }
  }
  EXPECT_THROW(y::read_yarp_conf(t.path() / "missing.conf"), y::NetworkError);
}

}  // namespace
