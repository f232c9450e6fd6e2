<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on loopback only, found by (and finding) Fast DDS through unicast
     discovery: no multicast, well-known ports (ParticipantIndex auto), and every
     participant index 0..31 of 127.0.0.1 probed, like our max_initial_peers_range. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
