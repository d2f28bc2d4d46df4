// The RPC client (what `yarp rpc` sends, byte for byte, and the raw reply it reads), ports that
// answer RPC, the remote world models fed through the client to stand-ins of MoBeE and the
// objectsPropertiesCollector, and the Bottles iKinGazeCtrl's streaming ports read.
#include <gtest/gtest.h>

#include <future>
#include <icv/hw/yarp/gaze_commands.hpp>
#include <icv/hw/yarp/rpc_client.hpp>
#include <icv/world/remote_port.hpp>

#include "fake_world_servers.hpp"
#include "yarp_peer.hpp"

namespace {

namespace y = icv::hw::yarp;
namespace w = icv::world;
using namespace std::chrono_literals;
using yarp_test::Bytes;

Bytes le32(std::uint32_t v) {
  return {std::uint8_t(v), std::uint8_t(v >> 8), std::uint8_t(v >> 16), std::uint8_t(v >> 24)};
}
Bytes f64(double d) {
  std::uint64_t u = 0;
  std::memcpy(&u, &d, 8);
  Bytes b;
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
  return b;
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

y::RpcOptions options_for(const yarp_test::FakeNameServer& ns, const std::string& target) {
  y::RpcOptions o;
  o.target = target;
  o.server = {"127.0.0.1", ns.port()};
  o.timeout = 30s;  // acks and replies from the test's own peers: long, so that load cannot fail them
  return o;
}

TEST(YarpRpc, SendsWhatYarpRpcSendsAndReadsTheRawReplyBeforeTheAck) {
  const yarp_test::Watchdog watchdog;
  yarp_test::FakeNameServer ns;
  yarp_test::RawListener server;
  ns.add("/MoBeE/world", server.port());
  y::RpcClient rpc(options_for(ns, "/MoBeE/world"));
  const y::Bottle command{"mk", "sph", 0.04, -0.3, 0.0, 0.1};
  auto reply = std::async(std::launch::async, [&] { return rpc.call(command); });

  yarp_test::RawSocket s = server.accept();
  EXPECT_EQ(s.receive(yarp_test::tcp_header("/icv/rpc").size()), yarp_test::tcp_header("/icv/rpc"));
  s.send(yarp_test::yarp_number(server.port()));
  // "mk sph 0.04 -0.3 0.0 0.1": a mixed list of 2 strings and 4 float64 (tag 10).
  const Bytes bottle = cat({le32(256),
                            le32(6),
                            le32(4),
                            le32(2),
                            {'m', 'k'},
                            le32(4),
                            le32(3),
                            {'s', 'p', 'h'},
                            le32(10),
                            f64(0.04),
                            le32(10),
                            f64(-0.3),
                            le32(10),
                            f64(0.0),
                            le32(10),
                            f64(0.1)});
  const Bytes index = cat({{'Y', 'A', 10, 0, 0, 0, 'R', 'P', 2, 1},
                           Bytes(8, 0xff),
                           le32(8),
                           le32(static_cast<std::uint32_t>(bottle.size())),
                           le32(0)});
  const Bytes expected = cat({index, {0, 0, 0, 0, '~', 'd', 0, 1}, bottle});
  EXPECT_EQ(s.receive(expected.size()), expected);
  // The reply in two pieces (a Bottle has no framing: the client must wait for all of it), then
  // the ack.
  const Bytes answer = cat({le32(256 + 4), le32(1), le32(4), {'s', 'p', 'h', '1'}});
  s.send(Bytes(answer.begin(), answer.begin() + 6));
  std::this_thread::sleep_for(50ms);
  s.send(cat({Bytes(answer.begin() + 6, answer.end()), yarp_test::yarp_number(0)}));
  EXPECT_EQ(reply.get(), (y::Bottle{"sph1"}));
  EXPECT_EQ(rpc.stats().calls, 1);
  EXPECT_EQ(rpc.stats().connects, 1);
}

TEST(YarpRpc, OurPortAnswersRpcOverTcpAndTextAck) {
  const yarp_test::Watchdog watchdog;
  yarp_test::FakeNameServer ns;
  yarp_test::FakeMobee mobee(ns.port());
  y::RpcClient rpc(options_for(ns, "/MoBeE/world"));
  EXPECT_EQ(rpc.call(y::Bottle{"mk", "sph", 0.04, -0.3, 0.0, 0.1}), (y::Bottle{"sph1"}));
  EXPECT_EQ(rpc.call(y::Bottle{"ls"}), (y::Bottle{"sph1"}));
  // Old `yarp rpc` (text_ack): "d", the command as text; the reply as text, then <ACK>.
  yarp_test::RawSocket t = yarp_test::RawSocket::connect(ns.port_of("/MoBeE/world"));
  t.send("CONNACK /old_rpc\r\n");
  EXPECT_EQ(t.receive_until("\r\n"), "Welcome /old_rpc\r\n");
  t.send("d\r\nmk box 0.1 1 2 3\r\n");
  EXPECT_EQ(t.receive_until("<ACK>\r\n"), "box2\r\n<ACK>\r\n");
  EXPECT_EQ(mobee.commands(),
            (std::vector<std::string>{"mk sph 0.04 -0.3 0.0 0.1", "ls", "mk box 0.1 1 2 3"}));
}

TEST(YarpRpc, ABrokenLinkIsReconnectedOnceAndTheCommandSentAgain) {
  const yarp_test::Watchdog watchdog;
  yarp_test::FakeNameServer ns;
  y::RpcClient rpc(options_for(ns, "/MoBeE/world"));
  {
    yarp_test::FakeMobee first(ns.port());
    EXPECT_EQ(rpc.call(y::Bottle{"mk", "sph", 0.04, 0.0, 0.0, 0.0}), (y::Bottle{"sph1"}));
  }  // MoBeE restarts, on another port
  yarp_test::FakeMobee second(ns.port());
  EXPECT_EQ(rpc.call(y::Bottle{"mk", "sph", 0.04, 0.0, 0.0, 0.0}), (y::Bottle{"sph1"}));
  EXPECT_EQ(second.commands().size(), 1u);
  EXPECT_EQ(rpc.stats().reconnects, 1);
  EXPECT_EQ(rpc.stats().connects, 2);
  EXPECT_EQ(rpc.stats().failures, 0);
}

TEST(YarpRpc, ASilentServerTimesOutAndCallsFailAtOnceDuringTheBackOff) {
  const yarp_test::Watchdog watchdog;
  yarp_test::FakeNameServer ns;
  yarp_test::RawListener server;
  ns.add("/slow", server.port());
  y::RpcOptions o = options_for(ns, "/slow");
  o.timeout = 300ms;
  o.backoff = 5000ms;
  y::RpcClient rpc(o);
  yarp_test::PeerThread peer([&] {
    yarp_test::RawSocket s = server.accept();
    s.receive(yarp_test::tcp_header("/icv/rpc").size());
    s.send(yarp_test::yarp_number(server.port()));
    s.receive_some();                 // the command, never answered
    EXPECT_TRUE(s.closed_by_peer());  // the client gives the connection up
  });
  try {
    rpc.call(y::Bottle{"ls"});
    ADD_FAILURE() << "no timeout";
  } catch (const y::TimeoutError& e) {
    EXPECT_NE(std::string(e.what()).find("/slow: no reply within 300 ms"), std::string::npos) << e.what();
  }
  peer.join();
  try {
    rpc.call(y::Bottle{"ls"});
    ADD_FAILURE() << "no error during the back-off";
  } catch (const y::NetworkError& e) {
    EXPECT_NE(std::string(e.what()).find("/slow: unavailable"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(server.pending(100)) << "no new connection during the back-off";
  EXPECT_EQ(rpc.stats().failures, 2);
}

TEST(YarpRpc, AnUnregisteredPortOrNoNameServerIsAnErrorNamingThePort) {
  const yarp_test::Watchdog watchdog;
  yarp_test::FakeNameServer ns;
  y::RpcClient missing(options_for(ns, "/MoBeE/world"));
  EXPECT_THROW(
      {
        try {
          missing.connect();
        } catch (const y::NetworkError& e) {
          EXPECT_STREQ(e.what(), "/MoBeE/world is not registered with the name server");
          throw;
        }
      },
      y::NetworkError);
  y::RpcOptions o = options_for(ns, "/MoBeE/world");
  o.server = {"127.0.0.1", yarp_test::RawListener().port()};  // nobody listens there any more
  y::RpcClient nowhere(o);
  try {
    nowhere.call(y::Bottle{"ls"});
    ADD_FAILURE();
  } catch (const y::NetworkError& e) {
    EXPECT_NE(std::string(e.what()).find("/MoBeE/world: no name server at 127.0.0.1:"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(y::RpcClient(options_for(ns, "MoBeE")), y::NetworkError);
}

w::ObjectState ball(Eigen::Vector3d p) {
  w::ObjectState s;
  s.name = "ball";
  s.frame = "root";
  s.position = p;
  s.left = w::Box{10, 20, 30, 40};
  return s;
}

TEST(YarpRpc, MoBeEGetsMkDefAndSetThroughTheClient) {
  const yarp_test::Watchdog watchdog;
  yarp_test::FakeNameServer ns;
  yarp_test::FakeMobee mobee(ns.port());
  w::RemotePortOptions o;
  o.server = ns.address();
  auto remote = w::open_remote_world("mobee:/MoBeE/world", o);
  EXPECT_EQ(remote->name(), "mobee:/MoBeE/world");
  remote->update(ball({-0.25, 0.125, 0.5}), w::Update::created);
  remote->update(ball({-0.25, 0.125, 0.501}), w::Update::updated);  // under 2 mm: nothing sent
  remote->update(ball({-0.25, 0.125, 0.75}), w::Update::updated);
  EXPECT_EQ(mobee.commands(), (std::vector<std::string>{"ls", "mk sph 0.04 -0.25 0.125 0.5", "def sph1 tgt",
                                                        "set sph1 -0.25 0.125 0.75"}));
  // What arrived is the Bottle itself, not its text: strings and float64s.
  const y::Bottle set = mobee.bottles().back();  // a copy: bottles() returns a copy of the list
  EXPECT_EQ(set, (y::Bottle{"set", "sph1", -0.25, 0.125, 0.75}));
  EXPECT_TRUE(set[2].is(y::Type::float64));
}

TEST(YarpRpc, TheCollectorGetsAddThenSetByTheIdItGave) {
  const yarp_test::Watchdog watchdog;
  yarp_test::FakeNameServer ns;
  yarp_test::FakeOpc opc(ns.port());
  w::RemotePortOptions o;
  o.server = ns.address();
  auto remote = w::open_remote_world("opc:/memory/rpc", o);
  remote->update(ball({0.125, 0.25, 0.5}), w::Update::created);
  remote->update(ball({0.125, 0.25, 0.75}), w::Update::updated);
  EXPECT_EQ(opc.commands(),
            (std::vector<std::string>{
                "[ask] (all)",
                "[add] ((name ball) (position_3d (0.125 0.25 0.5)) (position_2d_left (10.0 20.0 30.0 40.0)))",
                "[set] ((id 7) (position_3d (0.125 0.25 0.75)) (position_2d_left (10.0 20.0 30.0 40.0)))"}));
  EXPECT_TRUE(opc.bottles()[1][0].is(y::Type::vocab32));
  // A collector that refuses: the error names the remote, the command and the reply.
  opc.refuse(true);
  try {
    remote->update(ball({0.125, 0.25, 1.0}), w::Update::updated);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("was answered \"[nack]\""), std::string::npos) << e.what();
  }
}

TEST(YarpRpc, OpeningARemoteWorldChecksTheSpecAndThePort) {
  const yarp_test::Watchdog watchdog;
  yarp_test::FakeNameServer ns;
  w::RemotePortOptions o;
  o.server = ns.address();
  const auto message = [&](const std::string& spec) {
    try {
      w::open_remote_world(spec, o);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("gazebo:/world"),
            "'gazebo:/world': expected mobee:/PORT or opc:/PORT, e.g. mobee:/MoBeE/world");
  EXPECT_EQ(message("/MoBeE/world"),
            "'/MoBeE/world': expected mobee:/PORT or opc:/PORT, e.g. mobee:/MoBeE/world");
  EXPECT_EQ(message("mobee:"), "'mobee:': needs a port name after mobee:, e.g. mobee:/MoBeE/world");
  EXPECT_EQ(message("opc:memory"), "'opc:memory': needs a port name after opc:, e.g. opc:/memory/rpc");
  EXPECT_EQ(message("mobee:/MoBeE/world"),
            "'mobee:/MoBeE/world': /MoBeE/world is not registered with the name server");
  yarp_test::FakeOpc opc(ns.port());
  opc.refuse(true);
  EXPECT_EQ(message("opc:/memory/rpc"), "'opc:/memory/rpc': \"[ask] (all)\" was answered \"[nack]\"");
}

TEST(YarpGazeCommands, TheBottlesIKinGazeCtrlReadsByteForByte) {
  // xd:i: a Vector of three doubles, on the wire a float64 list (256 + 10) without item tags.
  EXPECT_EQ(y::encode_bottle(y::gaze_xd_bottle(-0.3, 0.05, 0.1)),
            cat({le32(266), le32(3), f64(-0.3), f64(0.05), f64(0.1)}));
  // mono:i: "left u v z", a mixed list: a string and three float64 (z must be a double).
  EXPECT_EQ(y::encode_bottle(y::gaze_mono_bottle("left", 160.5, 120.25, 1.0)), cat({le32(256),
                                                                                    le32(4),
                                                                                    le32(4),
                                                                                    le32(4),
                                                                                    {'l', 'e', 'f', 't'},
                                                                                    le32(10),
                                                                                    f64(160.5),
                                                                                    le32(10),
                                                                                    f64(120.25),
                                                                                    le32(10),
                                                                                    f64(1.0)}));
  EXPECT_EQ(y::to_text(y::gaze_mono_bottle("right", 3, 4, 0.5)), "right 3.0 4.0 0.5");
}

}  // namespace
