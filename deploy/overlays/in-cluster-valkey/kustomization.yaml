# The service with a Valkey StatefulSet of its own in the same namespace.
#   kubectl create namespace tvi
#   kubectl -n tvi create secret generic tvi-service-api-keys --from-file=keys=./api-keys.txt
#   kubectl apply -k deploy/overlays/in-cluster-valkey -n tvi
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../../base
  - ../../valkey
secretGenerator:
  - name: tvi-service-cache
    literals:
      - url=redis://tvi-valkey:6379/0
generatorOptions:
  disableNameSuffixHash: false
