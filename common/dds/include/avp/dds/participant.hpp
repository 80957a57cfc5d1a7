#pragma once

#include <expected>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "avp/dds/topics.hpp"
#include "avp/util/command_line.hpp"

namespace avp::dds {

// How a participant reaches the others.
//  default:      Fast DDS's built-in transports: shared memory between
//                processes of one host, UDPv4 otherwise (multicast discovery).
//  udp-loopback: UDPv4 on 127.0.0.1 only, no shared memory (tests, captures).
//  udp-lan:      UDPv4 on every interface, no shared memory (containers, LAN
//                hosts); optionally unicast discovery via initial peers or a
//                discovery server.
enum class TransportProfile { kDefault, kUdpLoopback, kUdpLan };

std::expected<TransportProfile, std::string> parseTransportProfile(std::string_view text);
std::string_view toString(TransportProfile profile);

// DDS Security (PKI-DH authentication, access control, AES-GCM-GMAC). Paths
// are absolute. The permissions' subject_name must match the certificate's
// RFC 2253 subject exactly, or the participant cannot be created.
struct SecurityOptions {
  std::string identity_ca;      // CA certificate that signed the identities
  std::string identity_cert;    // this participant's certificate
  std::string private_key;
  std::string permissions_ca;
  std::string governance;       // signed governance document
  std::string permissions;      // signed permissions document
};

struct ParticipantOptions {
  int domain_id = 0;  // 0..232
  TransportProfile transport = TransportProfile::kDefault;
  std::string name = "avp";
  std::vector<std::string> initial_peers;       // IPv4 addresses for unicast discovery
  std::optional<std::string> discovery_server;  // "IP:PORT" of `fastdds discovery -i 0`
  std::optional<SecurityOptions> security;
};

inline constexpr int kMaxDomainId = 232;  // above, the RTPS ports overflow

// Registers --domain, --transport, --peers and --discovery-server.
void addParticipantOptions(CommandLine& cli);
// Reads them, falling back on AVP_DOMAIN, AVP_TRANSPORT, AVP_PEERS
// (comma-separated) and AVP_DISCOVERY_SERVER, then the defaults.
std::expected<ParticipantOptions, std::string> participantOptionsFrom(const CommandLine& cli, std::string name);

// One DDS participant of a process and the entities made from it. Topics,
// publishers and subscribers are created on first use and shared; everything
// is deleted with the participant.
class Participant {
 public:
  static std::expected<std::unique_ptr<Participant>, std::string> create(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* native() const { return participant_; }
  const ParticipantOptions& options() const { return options_; }

  // Finds or creates the topic, registering the type on first use.
  std::expected<eprosima::fastdds::dds::Topic*, std::string> topic(const TopicSpec& spec,
                                                                   eprosima::fastdds::dds::TypeSupport type);
  eprosima::fastdds::dds::Publisher* publisher(std::string_view partition);
  eprosima::fastdds::dds::Subscriber* subscriber(std::string_view partition);

 private:
  Participant(const ParticipantOptions& options, eprosima::fastdds::dds::DomainParticipant* participant);

  ParticipantOptions options_;
  eprosima::fastdds::dds::DomainParticipant* participant_;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*, std::less<>> topics_;
  std::map<std::string, eprosima::fastdds::dds::Publisher*, std::less<>> publishers_;
  std::map<std::string, eprosima::fastdds::dds::Subscriber*, std::less<>> subscribers_;
};

}  // namespace avp::dds
