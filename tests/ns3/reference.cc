// The ns-3 reference for covey's radio (issue 46, MODEL.md §8c): a static layout of nodes on
// one 802.11a ad-hoc channel at ns-3 3.37's defaults (YansWifiPhy, LogDistancePropagationLoss,
// ConstantSpeedPropagationDelay, ConstantRateWifiManager, the table-based error model), UDP
// traffic as `covey network FILE.toml` describes it, and per-link delivery and delay on stdout as
// CSV: `src,dst,distance_m,sent,received,mean_delay_s` (unicast adds `mac_retries`).
//
// Input on stdin, one setting a line (`covey network` and the tests write it from the TOML):
//   mode broadcast|unicast       rate_mbps 6          tx_power_dbm 20
//   path_loss_exponent 2         reference_loss_db 46.6777
//   packet_bytes 200             interval_s 0.01      jitter_s 0
//   duration_s 10                seed 1
//   node X Y Z                   (one per node, index = order)
//   sender I                     (broadcast: the senders; none listed = every node)
//   flow SRC DST INTERVAL_S      (unicast)
// Each sender's (each flow's) first packet is at U[0, interval) drawn from the seed, packet k at
// start + k·interval + U[0, jitter); packets are made in [0, duration_s), then 1 s drains.
//
// Build (Debian's libns3-dev; its .pc files are broken, so the libraries are named):
//   g++ -O2 -std=c++17 tests/ns3/reference.cc -o target/ns3-reference \
//     -lns3-core -lns3-network -lns3-internet -lns3-wifi -lns3-mobility -lns3-propagation
#include "ns3/core-module.h"
#include "ns3/internet-module.h"
#include "ns3/mobility-module.h"
#include "ns3/network-module.h"
#include "ns3/neighbor-cache-helper.h"
#include "ns3/wifi-module.h"

#include <cmath>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace ns3;

namespace {

struct Flow {
  uint32_t src;
  uint32_t dst;
  double interval_s;
};

struct Settings {
  std::string mode = "broadcast";
  int rate_mbps = 6;
  double tx_power_dbm = 20.0;
  double path_loss_exponent = 2.0;
  double reference_loss_db = 46.6777;
  uint32_t packet_bytes = 200;
  double interval_s = 0.01;
  double jitter_s = 0.0;
  double duration_s = 10.0;
  uint32_t seed = 1;
  std::vector<Vector> nodes;
  std::vector<uint32_t> senders;
  std::vector<Flow> flows;
};

Settings Read(std::istream& in) {
  Settings s;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::istringstream l(line);
    std::string key;
    if (!(l >> key) || key[0] == '#') continue;
    bool ok = true;
    if (key == "mode") ok = bool(l >> s.mode);
    else if (key == "rate_mbps") ok = bool(l >> s.rate_mbps);
    else if (key == "tx_power_dbm") ok = bool(l >> s.tx_power_dbm);
    else if (key == "path_loss_exponent") ok = bool(l >> s.path_loss_exponent);
    else if (key == "reference_loss_db") ok = bool(l >> s.reference_loss_db);
    else if (key == "packet_bytes") ok = bool(l >> s.packet_bytes);
    else if (key == "interval_s") ok = bool(l >> s.interval_s);
    else if (key == "jitter_s") ok = bool(l >> s.jitter_s);
    else if (key == "duration_s") ok = bool(l >> s.duration_s);
    else if (key == "seed") ok = bool(l >> s.seed);
    else if (key == "node") {
      double x, y, z;
      ok = bool(l >> x >> y >> z);
      s.nodes.push_back(Vector(x, y, z));
    } else if (key == "sender") {
      uint32_t i;
      ok = bool(l >> i);
      s.senders.push_back(i);
    } else if (key == "flow") {
      Flow f;
      ok = bool(l >> f.src >> f.dst >> f.interval_s);
      s.flows.push_back(f);
    } else {
      std::cerr << "stdin:" << n << ": unknown key `" << key << "`\n";
      std::exit(2);
    }
    if (!ok) {
      std::cerr << "stdin:" << n << ": `" << key << "` needs a value: " << line << "\n";
      std::exit(2);
    }
  }
  if (s.mode != "broadcast" && s.mode != "unicast") {
    std::cerr << "mode: expected broadcast or unicast, got " << s.mode << "\n";
    std::exit(2);
  }
  if (s.senders.empty()) {
    for (uint32_t i = 0; i < s.nodes.size(); ++i) s.senders.push_back(i);
  }
  return s;
}

/// What a link saw: packets sent to it and received, the sum of their delays.
struct Link {
  uint64_t sent = 0;
  uint64_t received = 0;
  double delay_sum_s = 0.0;
};

const uint16_t kPort = 9;
std::map<std::pair<uint32_t, uint32_t>, Link> g_links;
std::map<uint64_t, std::pair<uint32_t, Time>> g_sent;  // packet uid → (sender, send time)
std::map<uint32_t, uint64_t> g_data_tx;                // node → data frames put on the air
std::vector<Ptr<Socket>> g_tx;
uint32_t g_payload = 0;

void Receive(uint32_t me, Ptr<Socket> socket) {
  Ptr<Packet> p;
  while ((p = socket->Recv())) {
    auto it = g_sent.find(p->GetUid());
    if (it == g_sent.end()) continue;
    Link& l = g_links[{it->second.first, me}];
    l.received += 1;
    l.delay_sum_s += (Simulator::Now() - it->second.second).GetSeconds();
  }
}

void Send(uint32_t src, Ptr<Socket> socket, std::vector<uint32_t> to) {
  Ptr<Packet> p = Create<Packet>(g_payload);
  g_sent[p->GetUid()] = {src, Simulator::Now()};
  for (uint32_t d : to) g_links[{src, d}].sent += 1;
  socket->Send(p);
}

void PhyTx(uint32_t node, Ptr<const Packet> p, double) {
  // Data frames only: an ACK is 14 bytes.
  if (p->GetSize() > 14) g_data_tx[node] += 1;
}

}  // namespace

int main(int argc, char** argv) {
  CommandLine cmd;
  cmd.Parse(argc, argv);
  Settings s = Read(std::cin);
  RngSeedManager::SetSeed(s.seed);
  RngSeedManager::SetRun(1);
  g_payload = s.packet_bytes;

  NodeContainer nodes;
  nodes.Create(s.nodes.size());
  std::ostringstream mode;
  mode << "OfdmRate" << s.rate_mbps << "Mbps";
  WifiHelper wifi;
  wifi.SetStandard(WIFI_STANDARD_80211a);
  // Broadcasts at the data rate (ns-3's NonUnicastMode would otherwise send them at 6 Mb/s).
  wifi.SetRemoteStationManager("ns3::ConstantRateWifiManager", "DataMode",
                               StringValue(mode.str()), "NonUnicastMode",
                               StringValue(mode.str()));
  YansWifiChannelHelper channel;
  channel.SetPropagationDelay("ns3::ConstantSpeedPropagationDelayModel");
  channel.AddPropagationLoss("ns3::LogDistancePropagationLossModel", "Exponent",
                             DoubleValue(s.path_loss_exponent), "ReferenceLoss",
                             DoubleValue(s.reference_loss_db));
  YansWifiPhyHelper phy;
  phy.SetChannel(channel.Create());
  phy.Set("TxPowerStart", DoubleValue(s.tx_power_dbm));
  phy.Set("TxPowerEnd", DoubleValue(s.tx_power_dbm));
  WifiMacHelper mac;
  mac.SetType("ns3::AdhocWifiMac");
  NetDeviceContainer devices = wifi.Install(phy, mac, nodes);

  MobilityHelper mobility;
  Ptr<ListPositionAllocator> at = CreateObject<ListPositionAllocator>();
  for (const Vector& v : s.nodes) at->Add(v);
  mobility.SetPositionAllocator(at);
  mobility.SetMobilityModel("ns3::ConstantPositionMobilityModel");
  mobility.Install(nodes);

  InternetStackHelper internet;
  internet.Install(nodes);
  Ipv4AddressHelper ip;
  ip.SetBase("10.1.0.0", "255.255.0.0");
  Ipv4InterfaceContainer ifaces = ip.Assign(devices);
  // No ARP exchange before the first unicast packet: every cache is filled at the start.
  NeighborCacheHelper neighbours;
  neighbours.PopulateNeighborCache();

  for (uint32_t i = 0; i < nodes.GetN(); ++i) {
    Ptr<Socket> rx = Socket::CreateSocket(nodes.Get(i), UdpSocketFactory::GetTypeId());
    rx->Bind(InetSocketAddress(Ipv4Address::GetAny(), kPort));
    rx->SetRecvCallback(MakeBoundCallback(&Receive, i));
    devices.Get(i)->GetObject<WifiNetDevice>()->GetPhy()->TraceConnectWithoutContext(
        "PhyTxBegin", MakeBoundCallback(&PhyTx, i));
  }

  Ptr<UniformRandomVariable> u = CreateObject<UniformRandomVariable>();
  auto schedule = [&](uint32_t src, Ptr<Socket> socket, std::vector<uint32_t> to,
                      double interval) {
    double start = u->GetValue(0.0, interval);
    for (uint64_t k = 0;; ++k) {
      double t = start + k * interval + (s.jitter_s > 0 ? u->GetValue(0.0, s.jitter_s) : 0.0);
      if (start + k * interval >= s.duration_s) break;
      Simulator::Schedule(Seconds(t), &Send, src, socket, to);
    }
  };
  if (s.mode == "broadcast") {
    for (uint32_t src : s.senders) {
      Ptr<Socket> tx = Socket::CreateSocket(nodes.Get(src), UdpSocketFactory::GetTypeId());
      tx->SetAllowBroadcast(true);
      tx->Connect(InetSocketAddress(Ipv4Address("255.255.255.255"), kPort));
      g_tx.push_back(tx);
      std::vector<uint32_t> to;
      for (uint32_t d = 0; d < nodes.GetN(); ++d)
        if (d != src) to.push_back(d);
      schedule(src, tx, to, s.interval_s);
    }
  } else {
    for (const Flow& f : s.flows) {
      Ptr<Socket> tx = Socket::CreateSocket(nodes.Get(f.src), UdpSocketFactory::GetTypeId());
      tx->Connect(InetSocketAddress(ifaces.GetAddress(f.dst), kPort));
      g_tx.push_back(tx);
      schedule(f.src, tx, {f.dst}, f.interval_s);
    }
  }
  Simulator::Stop(Seconds(s.duration_s + 1.0));
  Simulator::Run();

  std::cout << "src,dst,distance_m,sent,received,mean_delay_s";
  if (s.mode == "unicast") std::cout << ",mac_retries";
  std::cout << "\n";
  std::cout.precision(9);
  auto row = [&](uint32_t a, uint32_t b, uint64_t retries, bool unicast) {
    const Link& l = g_links[{a, b}];
    Vector pa = s.nodes[a], pb = s.nodes[b];
    double d = std::sqrt((pa.x - pb.x) * (pa.x - pb.x) + (pa.y - pb.y) * (pa.y - pb.y) +
                         (pa.z - pb.z) * (pa.z - pb.z));
    std::cout << a << "," << b << "," << d << "," << l.sent << "," << l.received << ",";
    if (l.received > 0) std::cout << l.delay_sum_s / l.received;
    else std::cout << "nan";
    if (unicast) std::cout << "," << retries;
    std::cout << "\n";
  };
  if (s.mode == "broadcast") {
    for (uint32_t src : s.senders)
      for (uint32_t d = 0; d < nodes.GetN(); ++d)
        if (d != src) row(src, d, 0, false);
  } else {
    for (const Flow& f : s.flows) {
      uint64_t sent = g_links[{f.src, f.dst}].sent;
      uint64_t tx = g_data_tx[f.src];
      row(f.src, f.dst, tx > sent ? tx - sent : 0, true);
    }
  }
  Simulator::Destroy();
  return 0;
}
