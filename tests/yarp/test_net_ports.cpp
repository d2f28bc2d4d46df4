// Ports through real sockets on 127.0.0.1: an output port read the ways `yarp read` and the
// independent client read (admin [add], 'r' turnaround), its admin commands, readers that are too
// slow, our input port reading our output port both ways, and live encoder readings.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "icv/hw/encoders.hpp"
#include "icv/hw/yarp/encoder_reader.hpp"
#include "icv/hw/yarp/input_port.hpp"
#include "icv/hw/yarp/port.hpp"
#include "yarp_peer.hpp"

namespace {

namespace y = icv::hw::yarp;
using E = y::StreamDecoder::Event;
using yarp_test::Bytes;
using yarp_test::FakeNameServer;
using yarp_test::PeerThread;
using yarp_test::RawListener;
using yarp_test::RawSocket;
using namespace std::chrono_literals;

y::PortOptions port_options(const FakeNameServer& ns, const std::string& name) {
  y::PortOptions o;
  o.name = name;
  o.server = {"127.0.0.1", ns.port()};
  o.timeout = 30s;  // acks and replies from the test's own peers: long, so that load cannot fail them
  return o;
}

using yarp_test::eventually;

// A reader that connects to `port` and turns the connection around, as the independent client
// of the capture did with the camera.
RawSocket turnaround_reader(int port, const std::string& name) {
  RawSocket r = RawSocket::connect(port);
  r.send(yarp_test::tcp_header(name));
  EXPECT_EQ(r.receive(8), yarp_test::yarp_number(port));
  r.send(y::encode_command_message('r'));
  EXPECT_EQ(r.receive(8), yarp_test::yarp_number(0));  // the 'r' acknowledged
  return r;
}

TEST(YarpPort, AReaderAddedLikeYarpReadGetsEveryBottleWithItsEnvelope) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  y::Port out(port_options(ns, "/icv/detections:o"));
  RawListener listener;
  ns.add("/reader", listener.port());
  std::vector<std::pair<y::Envelope, y::Bottle>> got;
  PeerThread reader([&] {
    RawSocket s = listener.accept();
    y::StreamDecoder d(y::StreamDecoder::Start::handshake);
    Bytes pending;
    EXPECT_EQ(yarp_test::next_event(s, d, pending), E::handshake);
    EXPECT_EQ(d.sender(), "/icv/detections:o");
    EXPECT_EQ(d.carrier(), y::Carrier::tcp);
    s.send(yarp_test::yarp_number(listener.port()));
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(yarp_test::next_event(s, d, pending), E::message);
      const y::Payload p = y::parse_payload(d.payload());
      EXPECT_TRUE(p.envelope);
      got.emplace_back(p.envelope.value_or(y::Envelope{}), y::decode_bottle(p.body));
      s.send(yarp_test::yarp_number(0));
    }
  });
  EXPECT_EQ(yarp_test::admin(out.address().port, "[add] \"tcp://reader\""),
            "0 \"Added connection from /icv/detections:o to tcp://reader\\r\\n\"\r\n");
  ASSERT_TRUE(eventually([&] { return out.output_count() == 1; }));
  for (int i = 0; i < 5; ++i) {
    out.write(y::Bottle{y::Bottle{"name", "teabox"}, y::Bottle{"stamp", 100.5 + i}},
              y::Envelope{i, 100.5 + i});
    ASSERT_TRUE(eventually([&] { return out.stats().messages_out == i + 1; })) << i;
  }
  reader.join();
  ASSERT_EQ(got.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(got[static_cast<std::size_t>(i)].first, (y::Envelope{i, 100.5 + i}));
    EXPECT_EQ(
        y::to_text(got[static_cast<std::size_t>(i)].second, {.floats = y::TextOptions::Floats::shortest}),
        "(name teabox) (stamp " + std::to_string(100 + i) + ".5)");
  }
  EXPECT_EQ(out.stats().not_sent, 0);
}

TEST(YarpPort, ATurnaroundReaderGetsWhatIsWritten) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  y::Port out(port_options(ns, "/icv/out"));
  RawSocket r = turnaround_reader(out.address().port, "/icvpy/reader");
  ASSERT_TRUE(eventually([&] { return out.output_count() == 1; }));
  EXPECT_EQ(out.routes().at(0).to, "/icvpy/reader");
  out.write(y::Bottle{1, 2, 3});
  const Bytes expected = y::encode_bottle_message(y::Bottle{1, 2, 3});
  EXPECT_EQ(r.receive(expected.size()), expected);
  r.send(yarp_test::yarp_number(0));
  EXPECT_TRUE(eventually([&] { return out.stats().messages_out == 1; }));
}

TEST(YarpPort, AdminCommandsListHelpVerAndDel) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  std::atomic<int> received{0};
  y::Port port(port_options(ns, "/icv/port"), [&](const y::Payload&, const std::string& from) {
    EXPECT_EQ(from, "/writer");
    ++received;
  });
  const int p = port.address().port;
  EXPECT_EQ(yarp_test::admin(p, "[list] [in]"), "\r\n");
  // A writer connects and sends one data message, as yarp write does.
  RawSocket w = RawSocket::connect(p);
  w.send(yarp_test::tcp_header("/writer"));
  EXPECT_EQ(w.receive(8), yarp_test::yarp_number(p));
  w.send(y::encode_bottle_message(y::Bottle{"hello"}));
  EXPECT_EQ(w.receive(8), yarp_test::yarp_number(0));
  EXPECT_TRUE(eventually([&] { return received.load() == 1; }));
  EXPECT_EQ(yarp_test::admin(p, "[list] [in]"), "\"/writer\"\r\n");
  EXPECT_EQ(yarp_test::admin(p, "[list] [in] \"/writer\""),
            "(from \"/writer\") (to \"/icv/port\") (carrier tcp)\r\n");
  EXPECT_EQ(yarp_test::admin(p, "[list] [out]"), "\r\n");
  EXPECT_EQ(yarp_test::admin(p, "[ver]"), "[ver] 1 2 3\r\n");
  EXPECT_EQ(yarp_test::admin(p, "[help]").rfind("[many] \"[help]", 0), 0u);
  EXPECT_EQ(yarp_test::admin(p, "[bogus]"), "[fail] \"send [help] for the admin commands\"\r\n");
  EXPECT_EQ(yarp_test::admin(p, "[add] \"/nobody\""), "-1 \"Cannot find port /nobody\\r\\n\"\r\n");
  EXPECT_EQ(yarp_test::admin(p, "[add] \"udp://x\""),
            "-1 \"Carrier udp is not supported by /icv/port (tcp, fast_tcp)\\r\\n\"\r\n");
  EXPECT_EQ(yarp_test::admin(p, "[del] \"/writer\""),
            "0 \"Removed connection from /writer to /icv/port\\r\\n\"\r\n");
  EXPECT_TRUE(w.closed_by_peer());
  EXPECT_TRUE(eventually([&] { return !port.has_input_from("/writer"); }));
  EXPECT_EQ(yarp_test::admin(p, "[del] \"/writer\""),
            "-1 \"Could not find a connection to or from /writer\\r\\n\"\r\n");
}

TEST(YarpPort, AReaderThatNeverAcknowledgesIsDropped) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  auto o = port_options(ns, "/icv/out");
  o.timeout = 300ms;  // the only reader never acknowledges: nothing else depends on this timeout
  std::vector<std::string> lines;
  std::mutex lines_mutex;
  o.log = [&](const std::string& l) {
    std::lock_guard lock(lines_mutex);
    lines.push_back(l);
  };
  y::Port out(o);
  RawSocket stuck = turnaround_reader(out.address().port, "/stuck");
  ASSERT_TRUE(eventually([&] { return out.output_count() == 1; }));
  out.write(y::Bottle{1});
  EXPECT_TRUE(eventually([&] { return out.output_count() == 0; }));
  EXPECT_EQ(out.stats().readers_dropped, 1);
  EXPECT_TRUE(stuck.closed_by_peer());
  std::lock_guard lock(lines_mutex);
  bool told = false;
  for (const auto& l : lines)
    told = told || l.find("dropped the reader /stuck: no acknowledgement within 300 ms") != std::string::npos;
  EXPECT_TRUE(told);
}

TEST(YarpPort, WritesNeverWaitForAReaderThatDoesNotAcknowledge) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  auto o = port_options(ns, "/icv/out");
  o.timeout = 3600s;  // the stuck reader stays connected: a write that waited for it would hang
  y::Port out(o);
  RawSocket good = turnaround_reader(out.address().port, "/good");
  RawSocket stuck = turnaround_reader(out.address().port, "/stuck");
  ASSERT_TRUE(eventually([&] { return out.output_count() == 2; }));
  std::atomic<int> good_got{0};
  PeerThread acker([&] {
    y::StreamDecoder d(y::StreamDecoder::Start::established);
    Bytes pending;
    while (good_got.load() < 20) {
      if (yarp_test::next_event(good, d, pending) != E::message) continue;
      ++good_got;
      good.send(yarp_test::yarp_number(0));
    }
  });
  // One message at a time: the next is written once the good reader has the last one, so none
  // replaces another in its mailbox however slowly the threads are scheduled.
  for (int i = 0; i < 20; ++i) {
    out.write(y::Bottle{i});
    ASSERT_TRUE(eventually([&] { return good_got.load() > i; })) << "message " << i;
  }
  acker.join();
  // Many more while the stuck reader still holds the first: each write returns at once.
  for (int i = 0; i < 1000; ++i) out.write(y::Bottle{i});
  y::StreamDecoder d(y::StreamDecoder::Start::established);
  Bytes pending;
  ASSERT_EQ(yarp_test::next_event(stuck, d, pending), E::message);
  EXPECT_EQ(out.stats().messages_out, 20);
  EXPECT_EQ(out.output_count(), 2u);
  stuck.close();  // lets the port's destructor end at once
  good.close();
}

TEST(YarpPort, TheLastMessageReachesABusyReaderWhenThePortCloses) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  auto o = port_options(ns, "/icv/gaze/mono:o");
  o.timeout = 30s;  // the ack below may come late on a loaded machine
  auto out = std::make_unique<y::Port>(o);
  RawSocket r = turnaround_reader(out->address().port, "/reader");
  ASSERT_TRUE(eventually([&] { return out->output_count() == 1; }));
  out->write(y::Bottle{0});
  y::StreamDecoder d(y::StreamDecoder::Start::established);
  Bytes pending;
  ASSERT_EQ(yarp_test::next_event(r, d, pending), E::message);
  // The reader has not acknowledged the first message when the program writes its last one and
  // closes the port (icv-run's final gaze target): that one must still be sent.
  out->write(y::Bottle{1});
  std::jthread closer([&] { out.reset(); });
  ASSERT_TRUE(eventually([&] { return ns.port_of("/icv/gaze/mono:o") == 0; })) << "never unregistered";
  r.send(yarp_test::yarp_number(0));
  ASSERT_EQ(yarp_test::next_event(r, d, pending), E::message);
  EXPECT_EQ(y::decode_bottle(y::parse_payload(d.payload()).body), (y::Bottle{1}));
  r.send(yarp_test::yarp_number(0));
  closer.join();
  EXPECT_TRUE(r.closed_by_peer());
}

TEST(YarpPort, ABusyReaderMissesMessagesInsteadOfQueueingThem) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  y::Port out(port_options(ns, "/icv/out"));
  RawSocket r = turnaround_reader(out.address().port, "/slow");
  ASSERT_TRUE(eventually([&] { return out.output_count() == 1; }));
  // While the reader has not acknowledged the first message, the writer's later messages replace
  // each other in the mailbox; only the newest is sent next.
  out.write(y::Bottle{0});
  y::StreamDecoder d(y::StreamDecoder::Start::established);
  Bytes pending;
  ASSERT_EQ(yarp_test::next_event(r, d, pending), E::message);
  const auto first = y::decode_bottle(y::parse_payload(d.payload()).body);
  for (int i = 1; i < 5; ++i) out.write(y::Bottle{i});
  r.send(yarp_test::yarp_number(0));
  ASSERT_EQ(yarp_test::next_event(r, d, pending), E::message);
  EXPECT_EQ(y::decode_bottle(y::parse_payload(d.payload()).body), (y::Bottle{4}));
  r.send(yarp_test::yarp_number(0));
  EXPECT_TRUE(eventually([&] { return out.stats().messages_out == 2; }));
  EXPECT_EQ(out.stats().not_sent, 5 - 2);
  EXPECT_EQ(first, (y::Bottle{0}));
}

TEST(YarpInputPort, ReadsOurOwnOutputPortBothWays) {
  const yarp_test::Watchdog watchdog;
  for (const auto mode : {y::InputOptions::Connect::add, y::InputOptions::Connect::reverse}) {
    FakeNameServer ns;
    y::Port out(port_options(ns, "/src:o"));
    std::mutex m;
    std::vector<y::Bottle> got;
    y::InputOptions in;
    in.source = "/src:o";
    in.local_name = y::local_port_name("/icv", "/src:o");
    EXPECT_EQ(in.local_name, "/icv/src:i");
    in.server = {"127.0.0.1", ns.port()};
    in.connect = mode;
    y::InputPort reader(in, [&](const y::Payload& p, const std::string& from) {
      EXPECT_EQ(from, "/src:o");
      std::lock_guard lock(m);
      got.push_back(y::decode_bottle(p.body));
    });
    ASSERT_TRUE(reader.wait_connected(y::deadline_in(30s)));
    EXPECT_EQ(ns.port_of("/icv/src:i") > 0, mode == y::InputOptions::Connect::add);
    ASSERT_TRUE(eventually([&] { return out.output_count() == 1; }));
    EXPECT_EQ(out.routes().at(0).to, "/icv/src:i");
    for (int i = 0; i < 3; ++i) {
      out.write(y::Bottle{i, 0.5}, y::Envelope{i, 1.0 + i});
      ASSERT_TRUE(eventually([&] { return out.stats().messages_out == i + 1; }));
    }
    // The reader acknowledges a message before handling it.
    ASSERT_TRUE(eventually([&] {
      std::lock_guard lock(m);
      return got.size() == 3;
    }));
    std::lock_guard lock(m);
    EXPECT_EQ(got[2], (y::Bottle{2, 0.5}));
    EXPECT_EQ(reader.stats().dropped, 0);
  }
}

// The first rows of a real iCub recording (head: 6 joints, degrees) as the state port sends them.
std::vector<std::vector<double>> head_readings(std::size_t n) {
  const auto dir = icv_test::dataset_path("icub-localisation-leitner/clean");
  std::vector<std::vector<double>> rows;
  if (dir.empty()) return rows;
  std::ifstream in(dir / "reddot3d_all.csv");
  std::string line;
  std::getline(in, line);  // header: img1_cx_px, ..., head0_neck_pitch_deg (column 4), ...
  while (rows.size() < n && std::getline(in, line)) {
    std::istringstream cells(line);
    std::vector<double> row;
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
    rows.emplace_back(row.begin() + 4, row.begin() + 10);
  }
  return rows;
}

TEST(YarpEncoders, LiveReadingsArePairedByTheNearestEnvelopeTime) {
  const yarp_test::Watchdog watchdog;
  const auto rows = head_readings(20);
  if (rows.size() < 20) GTEST_SKIP() << "dataset ../shared/datasets/icub-localisation-leitner is absent";
  FakeNameServer ns;
  y::Port head(port_options(ns, "/icub/head/state:o"));
  icv::hw::SourceOptions so;
  so.yarp_server = ns.address();
  std::mutex log_mutex;
  std::vector<std::string> log;
  so.log = [&](const std::string& l) {
    std::lock_guard lock(log_mutex);
    log.push_back(l);
  };
  // Readings every 10 ms from t0, each sent once the port is connected.
  const double t0 = 1797187600.0;
  PeerThread sender([&] {
    if (!eventually([&] { return head.output_count() == 1; })) throw std::runtime_error("no reader");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      y::Bottle b;
      for (const double v : rows[i]) b.push_back(v);
      head.write(b, y::Envelope{static_cast<std::int64_t>(i), t0 + 0.01 * static_cast<double>(i)});
      if (!eventually([&] { return head.stats().messages_out == static_cast<std::int64_t>(i + 1); })) {
        throw std::runtime_error("reading not acknowledged");
      }
    }
    head.write(y::Bottle{1.0, 2.0});  // another width: rejected
  });
  const auto history = icv::hw::open_encoders("yarp:/icub/head/state:o", so);
  sender.join();
  const auto* reader = dynamic_cast<const y::EncoderReader*>(history.get());
  ASSERT_NE(reader, nullptr);
  ASSERT_TRUE(eventually([&] { return reader->readings() == 20 && reader->rejected() == 1; }));
  EXPECT_EQ(history->width(), 6u);
  const auto r = history->reading_near(t0 + 0.073, 0.02);  // nearest: t0 + 0.07, reading 7
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->timestamp, t0 + 0.07);
  EXPECT_EQ(r->values, rows[7]);
  EXPECT_FALSE(history->reading_near(t0 + 0.5, 0.02));  // nothing within 20 ms
  // The pointer form the localisation stage uses: this thread's copy.
  const icv::hw::EncoderReading* p = history->nearest(t0 + 0.118, 0.02);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->values, rows[12]);
  EXPECT_EQ(history->nearest(t0 + 0.5, 0.02), nullptr);
  EXPECT_EQ(history->reading_near(t0 - 0.001, 0.02)->values, rows[0]);
  // The readings either side, and the linear sync between them.
  const auto b = history->around(t0 + 0.073, 2);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[1].values, rows[7]);
  EXPECT_EQ(b[2].values, rows[8]);
  EXPECT_EQ(history->around(t0 + 0.5, 2).size(), 2u) << "the last two, none after";
  EXPECT_EQ(history->around(t0 - 0.5, 2).front().values, rows[0]);
  const auto mid = icv::hw::sample_encoders(*history, t0 + 0.075, 0.02, icv::hw::EncoderSync::linear);
  ASSERT_TRUE(mid && mid->interpolated);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_NEAR(mid->values[k], (rows[7][k] + rows[8][k]) / 2,
                1e-3 * std::abs(rows[8][k] - rows[7][k]) + 1e-9);
  }
  EXPECT_EQ(reader->latest()->values, rows[19]);
  EXPECT_EQ(ns.port_of("/icv/icub/head/state:i") > 0, true);
}

TEST(YarpEncoders, BadSpecsAndAbsentPortsAreSourceErrors) {
  const yarp_test::Watchdog watchdog;
  FakeNameServer ns;
  icv::hw::SourceOptions so;
  so.yarp_server = ns.address();
  so.max_reconnects = 1;
  so.initial_backoff = 10ms;
  EXPECT_THROW(icv::hw::open_encoders("yarp:", so), icv::hw::SourceError);
  try {
    icv::hw::open_encoders("yarp:/icub/nobody/state:o", so);
    ADD_FAILURE() << "an absent port opened";
  } catch (const icv::hw::SourceError& e) {
    EXPECT_NE(std::string(e.what()).find("/icub/nobody/state:o is not registered with the name server"),
              std::string::npos)
        << e.what();
  }
  so.yarp_server = "no-port";
  EXPECT_THROW(icv::hw::open_encoders("yarp:/icub/head/state:o", so), icv::hw::SourceError);
}

}  // namespace
