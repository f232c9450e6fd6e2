# DDS settings for `swarmsight record` in a secure swarm (only the dds: block
# is read): the recorder's own identity "recorder", made with
#   scripts/make_security.sh out/security --drones "1 2 3 4" --tools recorder
#   build/bin/swarmsight record --out out/bags/flight1 --config config/containers/secure_recorder.yaml
# A tool's permissions allow it to subscribe to every topic (docs/security.md).
dds:
  domain_id: 0
  transport: udp
  interfaces: [127.0.0.1]
  initial_peers: [127.0.0.1]
  security:
    enabled: true
    identity_ca: out/security/ca.cert.pem
    identity_certificate: out/security/recorder/cert.pem
    private_key: out/security/recorder/key.pem
    permissions_ca: out/security/ca.cert.pem
    governance: out/security/governance.p7s
    permissions: out/security/recorder/permissions.p7s
