<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.9 QoS profiles of ffteleop (docs/interfaces.md, "DDS topics").
  Loaded by common/edge/dds (ffteleop::dds::Participant); QoS lives here, not in
  code. Override the file with $FFTELEOP_DDS_PROFILES or ParticipantOptions.

  Profiles (participants; chosen by the programs' discovery option, README "Two hosts"):
    ffteleop_participant_loopback          this host only: UDPv4 on 127.0.0.1 (default)
    ffteleop_participant_multicast         a LAN: SPDP multicast, UDPv4 on every interface
                                           (or the interface option's whitelist)
    ffteleop_participant_unicast           no multicast: announcements to the peer hosts
    ffteleop_participant_discovery_client  a Fast DDS discovery server (discovery-server option)
  and endpoints:
    ffteleop_command_writer/_reader  ffteleop/command (master -> slave)
    ffteleop_state_writer/_reader    ffteleop/state   (slave -> master)
    ffteleop_operator_force_writer/_reader  ffteleop/operator_force
                                     (a haptic device's driver -> master, docs/operator-sources.md)

  The four endpoint profiles carry the same QoS; Fast DDS 2.9 has no profile
  inheritance, so it is repeated. Keep them identical unless measured.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <!--
    Intra-process delivery OFF: two participants of one process exchange
    samples over the loopback UDP transport, like separate processes. Fast DDS
    2.9.1 deadlocks otherwise: each participant's liveliness (WLP) assertion
    is delivered synchronously to the other's WLP reader while holding its own
    discovery mutex (lock-order inversion, Fast DDS PR #3115 / issue 16166),
    measured here as about 1 in 30 in-process runs with a 12.5 ms assertion
    period. It also makes in-process tests exercise the real transport.
    Library-wide: it applies once this file is loaded, to every participant
    created afterwards.
  -->
  <library_settings>
    <intraprocess_delivery>OFF</intraprocess_delivery>
  </library_settings>

  <profiles>
    <transport_descriptors>
      <!--
        The only transport: UDPv4 bound to the loopback interface. By default
        Fast DDS announces discovery by multicast on every interface, so a
        "local" run would also send onto the machine's network.
      -->
      <transport_descriptor>
        <transport_id>ffteleop_udpv4_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!--
          An initial peer without a port stands for the well-known ports of
          participant ids 0..range-1 on that host. The default 4 is too few for
          a lab run plus a DDS tool or two on one domain; 10 costs 10 small
          announcement datagrams per lease announcement, on loopback.
        -->
        <maxInitialPeersRange>10</maxInitialPeersRange>
      </transport_descriptor>
      <!--
        Real networks: UDPv4 on every interface; the programs' interface
        option restricts it (the whitelist is set in code over this profile).
      -->
      <transport_descriptor>
        <transport_id>ffteleop_udpv4</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>10</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="ffteleop_participant_loopback">
      <rtps>
        <!-- No built-in UDPv4-on-all-interfaces and no shared memory: the one
             transport above. UDP-only is also what docs/platform.md's latency
             figures were measured with. -->
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>ffteleop_udpv4_loopback</transport_id>
        </userTransports>
        <!-- User data (the two streams) to 127.0.0.1, unicast. -->
        <defaultUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </defaultUnicastLocatorList>
        <builtin>
          <!--
            Discovery without multicast (loopback carries none): listen on the
            unicast metatraffic port on 127.0.0.1 (port 0 = the RTPS
            well-known port of this domain and participant id). Giving a
            unicast list and no multicast list is what leaves the default
            multicast locator (239.255.0.1) out.
          -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <!-- ... and announce ourselves to the well-known unicast ports of
               participant ids 0..9 on 127.0.0.1 (maxInitialPeersRange). -->
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <discovery_config>
            <!--
              Participant lease 4 s, announced every 1 s (default 20 s / 3 s).
              A participant that misses the first announcements of a peer is
              found at the next periodic one: 1 s at worst instead of 3 s. A
              killed peer is dropped (its endpoints unmatched) after 4 s
              instead of 20 s; three lost announcements in a row are
              tolerated. Liveliness of the streams is much faster, see below.
            -->
            <leaseDuration>
              <sec>4</sec>
              <nanosec>0</nanosec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
              <nanosec>0</nanosec>
            </leaseAnnouncement>
            <!-- Default count (5), shorter period (default 100 ms): a peer
                 starting at the same time is found within tens of ms. -->
            <initialAnnouncements>
              <count>5</count>
              <period>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!--
      A LAN with multicast: the RTPS default discovery (SPDP on 239.255.0.1)
      and unicast user data, over UDPv4 only (no shared memory, so that two
      network namespaces on one machine really use their veth). Same lease
      and announcement timing as the loopback profile.
    -->
    <participant profile_name="ffteleop_participant_multicast">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>ffteleop_udpv4</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>4</sec>
              <nanosec>0</nanosec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
              <nanosec>0</nanosec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>5</count>
              <period>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!--
      No multicast (routed networks, clouds): listen for discovery on the
      unicast port of every (whitelisted) interface, send no multicast, and
      announce to the peer hosts (peer option), which ffteleop adds as initial peers at
      the well-known ports of participant ids 0..9 of the domain.
    -->
    <participant profile_name="ffteleop_participant_unicast">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>ffteleop_udpv4</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>0.0.0.0</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <discovery_config>
            <leaseDuration>
              <sec>4</sec>
              <nanosec>0</nanosec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
              <nanosec>0</nanosec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>5</count>
              <period>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!--
      A Fast DDS discovery server (`fastdds discovery -i 0 -l ADDRESS -p PORT`,
      Debian fastdds-tools): ffteleop makes the participant a CLIENT of the
      server at the discovery-server option's ADDRESS:PORT (server id 0's GUID prefix).
      Discovery then needs no multicast and no list of peers; DDS domains do
      not separate participants of one server, the topics' readers and
      writers still match by domain-independent topic name and type.
    -->
    <participant profile_name="ffteleop_participant_discovery_client">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>ffteleop_udpv4</transport_id>
        </userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>0.0.0.0</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

    <!--
      Endpoint QoS, the same for the four stream endpoints:
      * BEST_EFFORT on writer AND reader: Fast DDS's defaults differ (writer
        RELIABLE, reader BEST_EFFORT). A 1 kHz control stream wants the newest
        sample now, never a retransmission of an old one (RELIABLE measured
        2-4x the round trip here).
      * KEEP_LAST 1: only the newest sample matters; the reader acts on the
        newest seq.
      * VOLATILE: a late joiner must not get a stale command.
      * DEADLINE 10 ms on writer and reader (offered <= requested, so they
        match): ten 1 ms periods. Fast DDS reports a miss about 1 ms early and
        VM hiccups cause occasional false misses, so the slave's safe hold
        uses a count or a margin, not one miss.
      * LIVELINESS AUTOMATIC, lease 50 ms, asserted every 12.5 ms (lease / 4)
        by the writer's participant: three assertions in a row may be lost or
        late (VM hiccups) before a false loss, while a killed writer is still
        reported within 50 ms. The announcement period must be shorter than
        the lease or liveliness would lapse between assertions. Readers take
        the same lease (offered <= requested).
      * data_sharing OFF: Fast DDS turns data sharing on by itself for plain
        types between processes on one host, bypassing the transport, and then
        loses 0.2-0.8 % of samples at 1 kHz with KEEP_LAST 1 (docs/platform.md).
      * publishMode SYNCHRONOUS (writer): write() sends on the caller's thread,
        no hop through Fast DDS's sending thread; best effort never waits.
    -->
    <data_writer profile_name="ffteleop_command_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>50000000</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>12500000</nanosec>
          </announcement_period>
        </liveliness>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="ffteleop_command_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>50000000</nanosec>
          </lease_duration>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <data_writer profile_name="ffteleop_state_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>50000000</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>12500000</nanosec>
          </announcement_period>
        </liveliness>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="ffteleop_state_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>50000000</nanosec>
          </lease_duration>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <!--
      ffteleop-netem's readers: the stream readers' QoS (so they match the
      same writers) but KEEP_LAST 64: the relay must forward every sample,
      and its Asio thread may take a burst late, where depth 1 would lose all
      but the newest. The readers downstream of netem still keep only one.
    -->
    <data_reader profile_name="ffteleop_netem_command_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>50000000</nanosec>
          </lease_duration>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <data_reader profile_name="ffteleop_netem_state_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>50000000</nanosec>
          </lease_duration>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <!--
      ffteleop-view's readers (docs/view.md "Channels"): a watcher, not a
      control loop. They match the stream writers (BEST_EFFORT, VOLATILE,
      liveliness AUTOMATIC with the default infinite lease, which every
      offered lease satisfies) and ask for NO deadline, so a paused master or
      slave reports nothing here. KEEP_LAST 8: the view takes samples in the
      data-available callback, and a burst between two callbacks (netem
      releasing several at once) keeps up to 8 of them. data_sharing OFF, as
      for the streams.
    -->
    <data_reader profile_name="ffteleop_view_command_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <data_reader profile_name="ffteleop_view_state_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <!--
      ffteleop/operator_force (docs/operator-sources.md): a haptic device's
      driver -> ffteleop-master with operator device. The streams' QoS
      (BEST_EFFORT, VOLATILE, liveliness 50 ms, data sharing off, synchronous
      writes) with:
      * DEADLINE 10 ms on writer and reader (offered <= requested): a driver
        publishing at 1 kHz that misses ten periods is reported; the master's
        own stale timeout (safety.command_timeout_s, 20 ms) is what zeroes
        the force, as Fast DDS counts deadlines only after a first sample.
      * the reader keeps the last 8 samples (KEEP_LAST 8): the master takes
        every sample that arrived since its last tick, so that the
        derivative estimate sees each of them when the device sends none;
        the writer keeps 1.
    -->
    <data_writer profile_name="ffteleop_operator_force_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>50000000</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>12500000</nanosec>
          </announcement_period>
        </liveliness>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="ffteleop_operator_force_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>10000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>50000000</nanosec>
          </lease_duration>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <!--
      ffteleop/netem_stats (idl/ffteleop.idl, NetemStats): ffteleop-netem's
      statistics, one sample per direction once per second, for viewers.
      Telemetry, not a control stream:
      * RELIABLE: a 1 Hz sample is worth a retransmission.
      * TRANSIENT_LOCAL, writer KEEP_LAST 2: netem writes both directions back
        to back, so a reader joining late gets the latest of each direction.
        The reader keeps 8, a few seconds of both, for a slow taker.
      * no deadline and default (infinite) liveliness: a viewer tells a
        stopped netem from the stamps; nothing acts on a missed sample.
      * publishMode ASYNCHRONOUS (writer): write() only queues the sample, so
        netem's forwarding thread never encrypts or sends it itself;
        max_blocking_time 5 ms bounds a write that has to wait.
      * data_sharing OFF, as for the streams.
    -->
    <data_writer profile_name="ffteleop_netem_stats_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>2</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>0</sec>
            <nanosec>5000000</nanosec>
          </max_blocking_time>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>

    <data_reader profile_name="ffteleop_netem_stats_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
