apiVersion: v1
kind: Service
metadata:
  name: tvi-service
spec:
  selector:
    app.kubernetes.io/component: api
    app.kubernetes.io/instance: tvi-service
  ports:
    - name: http
      port: 80
      targetPort: http
      protocol: TCP
