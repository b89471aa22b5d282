# The service itself: Deployment, Service, PodDisruptionBudget, HorizontalPodAutoscaler.
# Not applied alone: an overlay adds where the shared cache is (overlays/in-cluster-valkey or
# overlays/external-valkey). See docs/operations.md, "Replicas on Kubernetes".
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/name: tvi-service
      app.kubernetes.io/part-of: tvi-service
    includeSelectors: false
resources:
  - deployment.yaml
  - service.yaml
  - pdb.yaml
  - hpa.yaml
images:
  - name: tvi-service
    newName: ghcr.io/tvi-service/tvi-service
    newTag: "0.1.0"
