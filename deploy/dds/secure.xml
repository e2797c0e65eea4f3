<?xml version="1.0" encoding="UTF-8"?>
<!--
  heed with DDS Security: Cyclone's authentication (PKI-DH), access control
  (permissions) and cryptography (AES-GCM) plugins, which Debian ships in
  libddsc0debian (deploy/MULTIHOST.md). Discovery as in unicast-peers.xml (the
  defaults keep everything on loopback). Each process names its identity:
    HEED_DDS_SECURITY_DIR   directory made by deploy/security/make-test-ca.sh (or
                            your own PKI with the same file names)
    HEED_DDS_IDENTITY       the participant's name: NAME.cert.pem / NAME.key.pem
    HEED_DDS_SECURITY_LIB   where the plugins are (default Debian's directory)
  plus HEED_DDS_ADDRESS, HEED_DDS_PEER_* and HEED_DDS_MAX_PARTICIPANTS as in
  unicast-peers.xml. A participant without an identity signed by the CA, or whose
  permissions are not signed by it, matches nobody: it neither reads nor writes
  any topic of a secured cell.
    HEED_DDS_SECURITY_DIR=/etc/heed/pki HEED_DDS_IDENTITY=planner \
      heed-planner --dds-config deploy/dds/secure.xml --domain 7
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="${HEED_DDS_ADDRESS:-127.0.0.1}" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <EnableMulticastLoopback>false</EnableMulticastLoopback>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>${HEED_DDS_MAX_PARTICIPANTS:-9}</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${HEED_DDS_PEER_TWIN:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_PERCEPTION:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_CONTROLLER:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_PLANNER:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_WEB:-127.0.0.1}"/>
        <Peer address="${HEED_DDS_PEER_TOOLS:-127.0.0.1}"/>
      </Peers>
    </Discovery>
    <Security>
      <Authentication>
        <Library path="${HEED_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${HEED_DDS_SECURITY_DIR:?names the PKI directory (deploy/security/make-test-ca.sh)}/ca.cert.pem</IdentityCA>
        <IdentityCertificate>file:${HEED_DDS_SECURITY_DIR}/${HEED_DDS_IDENTITY:?names this participant's identity}.cert.pem</IdentityCertificate>
        <PrivateKey>file:${HEED_DDS_SECURITY_DIR}/${HEED_DDS_IDENTITY}.key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="${HEED_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${HEED_DDS_SECURITY_DIR}/ca.cert.pem</PermissionsCA>
        <Governance>file:${HEED_DDS_SECURITY_DIR}/governance.p7s</Governance>
        <Permissions>file:${HEED_DDS_SECURITY_DIR}/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="${HEED_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
