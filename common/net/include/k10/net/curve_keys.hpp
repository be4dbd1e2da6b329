#pragma once
// CURVE key pairs for the cluster (ZeroMQ's CurveZMQ, libsodium underneath): generating them,
// the files k10-keygen writes, and the allowlists the image server accepts.
//
// Files: NAME.pub holds one Z85 public key (40 characters) on a line; lines starting with '#'
// are comments, so an allowlist file is any number of such lines. NAME.key holds "public KEY"
// and "secret KEY" lines, is created mode 0600 and is refused when group or others may read it.
#include <set>
#include <string>

namespace k10 {

struct CurveKeyPair {
    std::string publicKey, secretKey; // Z85, 40 characters each
};

// libzmq was built with CURVE (zmq_has("curve")).
bool curveAvailable();
CurveKeyPair generateCurveKeyPair();
// Writes BASE.key (0600, never over an existing file or through a link) and BASE.pub.
void writeCurveKeyPair(const CurveKeyPair& keys, const std::string& base);
// Reads a secret key file; InputError when it is missing, malformed, readable by group or
// others, or its public key does not belong to its secret key.
CurveKeyPair readCurveKeyPair(const std::string& path);
// Reads one public key (the first key line of a .pub file).
std::string readCurvePublicKey(const std::string& path);
// An allowlist: the keys of a file, or of every *.pub file in a folder. Empty is an error.
std::set<std::string> readCurveKeyList(const std::string& path);
// True for 40 characters of the Z85 alphabet that decode to 32 bytes.
bool isZ85Key(const std::string& text);

} // namespace k10
