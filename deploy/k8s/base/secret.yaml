# Tokens of the coordinator and the workers (docs/deploy.md, "Tokens and TLS"):
#   client-token  for clients (ascent submit/watch/result/list, the Python client);
#   worker-token  for workers (registration, and the coordinator's calls to workers).
# The pods mount them as files and read them through ASCENT_*_TOKEN_FILE; a token is never a
# command-line value. The values here are empty on purpose: the binaries refuse an empty token
# and do not start, so set real ones out of band (at least 16 visible characters), e.g.
#   head -c 32 /dev/urandom | base64 > client-token; head -c 32 /dev/urandom | base64 > worker-token
#   kubectl create secret generic ascent-tokens --from-file=client-token --from-file=worker-token \
#     --dry-run=client -o yaml | kubectl apply -f -
apiVersion: v1
kind: Secret
metadata:
  name: ascent-tokens
  labels:
    app.kubernetes.io/name: ascent
  annotations:
    kubernetes.io/description: "Bearer tokens of Ascent: client-token for clients, worker-token for workers."
type: Opaque
stringData:
  client-token: ""
  worker-token: ""
