<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 for focrt telemetry: loopback only, unicast discovery (no multicast), so nothing leaves
     this machine unless a deployment points CYCLONEDDS_URI at another file. Use: CYCLONEDDS_URI=file://$PWD/config/cyclonedds.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
