#include "avp/dds/participant.hpp"

#include <charconv>
#include <cstdlib>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace avp::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

std::expected<TransportProfile, std::string> parseTransportProfile(std::string_view text) {
  if (text == "default") return TransportProfile::kDefault;
  if (text == "udp-loopback") return TransportProfile::kUdpLoopback;
  if (text == "udp-lan") return TransportProfile::kUdpLan;
  return std::unexpected(
      fmt::format("unknown transport profile '{}': expected default, udp-loopback or udp-lan", text));
}

std::string_view toString(TransportProfile profile) {
  switch (profile) {
    case TransportProfile::kDefault: return "default";
    case TransportProfile::kUdpLoopback: return "udp-loopback";
    case TransportProfile::kUdpLan: return "udp-lan";
  }
  return "unknown";
}

void addParticipantOptions(CommandLine& cli) {
  cli.addOption("domain", "ID", "DDS domain id, 0..232 (env AVP_DOMAIN)", "0");
  cli.addOption("transport", "PROFILE", "default, udp-loopback or udp-lan (env AVP_TRANSPORT)", "default");
  cli.addOption("peers", "IP[,IP...]", "unicast discovery peers (env AVP_PEERS)");
  cli.addOption("discovery-server", "IP:PORT", "use a Fast DDS discovery server (env AVP_DISCOVERY_SERVER)");
}

namespace {

std::optional<std::string> flagOrEnv(const CommandLine& cli, const std::string& flag, const char* env) {
  if (cli.flag(flag)) return cli.value(flag);  // given on the command line
  if (const char* v = std::getenv(env); v != nullptr && *v != '\0') return std::string(v);
  return cli.value(flag);  // the default, if any
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::expected<void, std::string> checkIpv4(const std::string& ip, std::string_view what) {
  if (!frtps::IPLocator::isIPv4(ip)) return std::unexpected(fmt::format("{}: '{}' is not an IPv4 address", what, ip));
  return {};
}

}  // namespace

std::expected<ParticipantOptions, std::string> participantOptionsFrom(const CommandLine& cli, std::string name) {
  ParticipantOptions options;
  options.name = std::move(name);
  if (const auto domain = flagOrEnv(cli, "domain", "AVP_DOMAIN")) {
    int id = -1;
    const auto [end, ec] = std::from_chars(domain->data(), domain->data() + domain->size(), id);
    if (ec != std::errc() || end != domain->data() + domain->size() || id < 0 || id > kMaxDomainId) {
      return std::unexpected(fmt::format("domain id '{}' must be an integer in 0..{}", *domain, kMaxDomainId));
    }
    options.domain_id = id;
  }
  if (const auto transport = flagOrEnv(cli, "transport", "AVP_TRANSPORT")) {
    auto profile = parseTransportProfile(*transport);
    if (!profile) return std::unexpected(profile.error());
    options.transport = *profile;
  }
  if (const auto peers = flagOrEnv(cli, "peers", "AVP_PEERS")) {
    options.initial_peers = splitList(*peers);
    for (const auto& peer : options.initial_peers) {
      if (auto ok = checkIpv4(peer, "--peers"); !ok) return std::unexpected(ok.error());
    }
  }
  if (const auto server = flagOrEnv(cli, "discovery-server", "AVP_DISCOVERY_SERVER")) {
    const auto colon = server->rfind(':');
    if (colon == std::string::npos) return std::unexpected(fmt::format("--discovery-server '{}' is not IP:PORT", *server));
    if (auto ok = checkIpv4(server->substr(0, colon), "--discovery-server"); !ok) return std::unexpected(ok.error());
    options.discovery_server = *server;
  }
  return options;
}

namespace {

void applyTransport(const ParticipantOptions& options, fdds::DomainParticipantQos& qos) {
  if (options.transport == TransportProfile::kDefault) return;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  if (options.transport == TransportProfile::kUdpLoopback) udp->interfaceWhiteList.emplace_back("127.0.0.1");
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.push_back(udp);
}

void applyDiscovery(const ParticipantOptions& options, fdds::DomainParticipantQos& qos) {
  auto& builtin = qos.wire_protocol().builtin;
  for (const auto& peer : options.initial_peers) {
    frtps::Locator_t locator;
    frtps::IPLocator::setIPv4(locator, peer);
    locator.kind = LOCATOR_KIND_UDPv4;
    builtin.initialPeersList.push_back(locator);
  }
  if (options.discovery_server) {
    const auto colon = options.discovery_server->rfind(':');
    frtps::RemoteServerAttributes server;
    eprosima::fastdds::rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
    frtps::Locator_t locator;
    frtps::IPLocator::setIPv4(locator, options.discovery_server->substr(0, colon));
    locator.port = static_cast<std::uint32_t>(std::atoi(options.discovery_server->c_str() + colon + 1));
    server.metatrafficUnicastLocatorList.push_back(locator);
    builtin.discovery_config.discoveryProtocol = frtps::DiscoveryProtocol_t::CLIENT;
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
}

void applySecurity(const SecurityOptions& s, fdds::DomainParticipantQos& qos) {
  auto& p = qos.properties().properties();
  const auto file = [](const std::string& path) { return "file://" + path; };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(s.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(s.identity_cert));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(s.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file(s.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(s.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(s.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

std::expected<std::unique_ptr<Participant>, std::string> Participant::create(const ParticipantOptions& options) {
  if (options.domain_id < 0 || options.domain_id > kMaxDomainId) {
    return std::unexpected(fmt::format("domain id {} is outside 0..{}", options.domain_id, kMaxDomainId));
  }
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(options.name);
  applyTransport(options, qos);
  applyDiscovery(options, qos);
  if (options.security) applySecurity(*options.security, qos);
  auto* participant = fdds::DomainParticipantFactory::get_instance()->create_participant(options.domain_id, qos);
  if (participant == nullptr) {
    return std::unexpected(fmt::format(
        "cannot create a DDS participant on domain {} with transport {}{} (Fast DDS logs the cause above)",
        options.domain_id, toString(options.transport), options.security ? " and security" : ""));
  }
  spdlog::debug("DDS participant '{}' on domain {} ({})", options.name, options.domain_id,
                toString(options.transport));
  return std::unique_ptr<Participant>(new Participant(options, participant));
}

Participant::Participant(const ParticipantOptions& options, fdds::DomainParticipant* participant)
    : options_(options), participant_(participant) {}

Participant::~Participant() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::expected<fdds::Topic*, std::string> Participant::topic(const TopicSpec& spec, fdds::TypeSupport type) {
  std::lock_guard lock(mutex_);
  if (type.get_type_name() != spec.type_name) {
    return std::unexpected(fmt::format("topic {} carries {}, not {}", spec.name, spec.type_name, type.get_type_name()));
  }
  if (const auto it = topics_.find(spec.name); it != topics_.end()) return it->second;
  if (participant_->find_type(type.get_type_name()).empty() && type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    return std::unexpected(fmt::format("cannot register type {}", spec.type_name));
  }
  auto* topic = participant_->create_topic(std::string(spec.name), type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) return std::unexpected(fmt::format("cannot create topic {}", spec.name));
  topics_.emplace(std::string(spec.name), topic);
  return topic;
}

namespace {

// A publisher or subscriber per partition, made on first use: the two differ
// only in their QoS type and factory call.
template <typename Entity, typename Qos, typename Create>
Entity* entityFor(std::map<std::string, Entity*, std::less<>>& made, std::string_view partition, Qos qos,
                  Create create) {
  if (const auto it = made.find(partition); it != made.end()) return it->second;
  if (!partition.empty()) qos.partition().push_back(std::string(partition).c_str());
  Entity* entity = create(qos);
  made.emplace(std::string(partition), entity);
  return entity;
}

}  // namespace

fdds::Publisher* Participant::publisher(std::string_view partition) {
  std::lock_guard lock(mutex_);
  return entityFor(publishers_, partition, fdds::PUBLISHER_QOS_DEFAULT,
                   [&](const fdds::PublisherQos& qos) { return participant_->create_publisher(qos); });
}

fdds::Subscriber* Participant::subscriber(std::string_view partition) {
  std::lock_guard lock(mutex_);
  return entityFor(subscribers_, partition, fdds::SUBSCRIBER_QOS_DEFAULT,
                   [&](const fdds::SubscriberQos& qos) { return participant_->create_subscriber(qos); });
}

}  // namespace avp::dds
