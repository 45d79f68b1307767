from django.urls import path

from . import views

app_name = "live"
urlpatterns = [
    path("meshcat.js", views.meshcat_viewer_js, name="meshcat-js"),
    path("jobs/<int:job_id>/scene/", views.job_scene, name="scene"),
]
