"""Account routes (included at the site's root): sign-up, profile, watching, recent changes and feeds."""

from django.urls import path

from . import feeds, views

app_name = "accounts"

urlpatterns = [
    path("accounts/signup/", views.signup, name="signup"),
    path("accounts/pending/", views.pending, name="pending"),
    path("accounts/profile/", views.profile, name="profile"),
    path("accounts/watching/", views.watching, name="watching"),
    path("accounts/watch/<slug:slug>/", views.watch, name="watch"),
    path("accounts/documents/<slug:slug>/manage/", views.document_manage, name="document-manage"),
    path("changes/", views.changes, name="changes"),
    path("changes/feed/", feeds.SiteChangesFeed(), name="changes-feed"),
    path("changes/<slug:slug>/", views.document_changes, name="document-changes"),
    path("changes/<slug:slug>/feed/", feeds.DocumentChangesFeed(), name="document-changes-feed"),
]
