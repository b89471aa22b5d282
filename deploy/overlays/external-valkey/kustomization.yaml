# The service using a Valkey or Redis server run elsewhere (a managed one): its URL, with its
# password, in a Secret the operator makes:
#   kubectl -n tvi create secret generic tvi-service-cache \
#     --from-literal=url='redis://default:PASSWORD@valkey.example.internal:6379/0'
#   kubectl -n tvi create secret generic tvi-service-api-keys --from-file=keys=./api-keys.txt
#   kubectl apply -k deploy/overlays/external-valkey -n tvi
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
