from django.urls import path

from . import compare, learned_views, views

app_name = "planning"
urlpatterns = [
    path("recipe/<slug:slug>/", views.recipe_page, name="recipe"),
    path("new/", views.run_new, name="run-new"),
    path("compare/", compare.compare_page, name="compare"),
    path("runs/", views.run_list, name="run-list"),
    path("runs/create/", views.run_create, name="run-create"),
    path("runs/<int:pk>/", views.run_detail, name="run-detail"),
    path("runs/<int:pk>/simulate/", views.run_simulate, name="run-simulate"),
    path("runs/<int:pk>/<str:name>", views.run_download, name="run-download"),
    path("simulations/<int:pk>/", views.simulation_detail, name="simulation-detail"),
    path("simulations/<int:pk>/replay.html", views.simulation_replay, name="simulation-replay"),
    path("simulations/<int:pk>/facts/", learned_views.simulation_facts_save, name="simulation-facts-save"),
]
